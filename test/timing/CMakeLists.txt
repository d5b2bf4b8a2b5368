# Google Benchmark programs: every bench_<name>.cpp here becomes build/<preset>/bin/bench_<name>,
# linked against the whole core. They are run for the report (see docs/building.md), and ctest
# only smoke-runs each one briefly so that they keep building and working.
find_package(benchmark REQUIRED)
file(GLOB benches CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
foreach(src IN LISTS benches)
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_compile_options(${name} PRIVATE ${VISFORCE_HOST_CXX_FLAGS})
  target_link_libraries(${name} PRIVATE visforce_firmware_all benchmark::benchmark)
  add_test(NAME timing.${name}.smoke COMMAND ${name} --benchmark_min_time=0.001)
  set_tests_properties(timing.${name}.smoke PROPERTIES LABELS "timing" TIMEOUT 300)
endforeach()

# Fixed-count driver for callgrind instruction counts of the kinematics kernels (see its header).
add_executable(callgrind_core callgrind_core.cpp)
target_compile_options(callgrind_core PRIVATE ${VISFORCE_HOST_CXX_FLAGS})
target_link_libraries(callgrind_core PRIVATE visforce_robot)
add_test(NAME timing.callgrind_core.smoke COMMAND callgrind_core solve_damped 10)
set_tests_properties(timing.callgrind_core.smoke PROPERTIES LABELS "timing" TIMEOUT 60)

# The emulator's world (plant and sensors).
if(TARGET bench_world)
  target_link_libraries(bench_world PRIVATE visforce_emu_plant visforce_emu_camera visforce_emu_ft_noise)
endif()
