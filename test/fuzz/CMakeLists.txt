# Fuzz targets. Every test/fuzz/fuzz_<name>.cpp defines LLVMFuzzerTestOneInput and names the
# libraries it links in one or more lines of the form
#     // fuzz-deps: visforce_tff [other targets...]
# (read here; an unknown target fails the configure step). Seed inputs live in
# test/fuzz/corpus/<name>/, an optional libFuzzer dictionary in test/fuzz/<name>.dict.
#
# For each target:
#   fuzz_replay_<name>  every build: the target with a small driver (replay_main.cpp) that
#                       feeds each corpus file once; registered with ctest (label "fuzz").
#   fuzz_<name>         with VISFORCE_FUZZ=ON (the `fuzz` preset, clang): the libFuzzer
#                       executable; `tools/fuzz.sh [name] [seconds]` builds and runs it.
option(VISFORCE_FUZZ "Build the libFuzzer executables (clang; see the fuzz preset)" OFF)

file(GLOB fuzz_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_*.cpp)
list(SORT fuzz_sources)

if(VISFORCE_FUZZ)
  add_custom_target(visforce_fuzz_all)
endif()

foreach(src IN LISTS fuzz_sources)
  get_filename_component(stem ${src} NAME_WE)
  string(REGEX REPLACE "^fuzz_" "" name ${stem})

  file(STRINGS ${src} dep_lines REGEX "^//[ \t]*fuzz-deps:")
  set(deps)
  foreach(line IN LISTS dep_lines)
    string(REGEX REPLACE "^//[ \t]*fuzz-deps:[ \t]*" "" line "${line}")
    separate_arguments(line_deps UNIX_COMMAND "${line}")
    list(APPEND deps ${line_deps})
  endforeach()
  if(NOT deps)
    message(FATAL_ERROR "${src}: no '// fuzz-deps: <targets>' line (see test/fuzz/CMakeLists.txt)")
  endif()
  foreach(dep IN LISTS deps)
    if(NOT TARGET ${dep})
      message(FATAL_ERROR "${src}: fuzz-deps names '${dep}', which is not a target")
    endif()
  endforeach()

  set(corpus ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})

  add_executable(fuzz_replay_${name} ${src} replay_main.cpp)
  target_compile_options(fuzz_replay_${name} PRIVATE ${VISFORCE_HOST_CXX_FLAGS})
  target_link_libraries(fuzz_replay_${name} PRIVATE ${deps})
  if(EXISTS ${corpus})
    add_test(NAME fuzz.replay.${name} COMMAND fuzz_replay_${name} ${corpus})
  else()
    message(WARNING "${src}: no seed corpus in ${corpus}; the replay test feeds the empty input only")
    add_test(NAME fuzz.replay.${name} COMMAND fuzz_replay_${name})
  endif()
  set_tests_properties(fuzz.replay.${name} PROPERTIES LABELS "fuzz" TIMEOUT 300)
  if(VISFORCE_FUZZ)
    add_dependencies(visforce_fuzz_all fuzz_replay_${name})  # `ctest --preset fuzz` runs it
  endif()

  if(VISFORCE_FUZZ)
    add_executable(fuzz_${name} ${src})
    target_compile_options(fuzz_${name} PRIVATE ${VISFORCE_HOST_CXX_FLAGS})
    target_link_libraries(fuzz_${name} PRIVATE ${deps})
    target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
    add_dependencies(visforce_fuzz_all fuzz_${name})
  endif()
endforeach()
