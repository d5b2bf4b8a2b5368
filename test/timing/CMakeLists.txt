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

# The partition steps as fixed-count kernels (step_kernels.hpp), shared with the Cortex-M7 count
# in test/target; and the fixed-count drivers for callgrind built on them (see their headers).
add_library(visforce_step_kernels STATIC step_kernels.cpp)
target_compile_options(visforce_step_kernels PRIVATE ${VISFORCE_HOST_CXX_FLAGS})
target_include_directories(visforce_step_kernels PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(visforce_step_kernels PUBLIC visforce_force visforce_vision visforce_safety visforce_rt)
add_executable(callgrind_core callgrind_core.cpp)
target_compile_options(callgrind_core PRIVATE ${VISFORCE_HOST_CXX_FLAGS})
target_link_libraries(callgrind_core PRIVATE visforce_step_kernels)
add_test(NAME timing.callgrind_core.smoke COMMAND callgrind_core solve_damped 10)
set_tests_properties(timing.callgrind_core.smoke PROPERTIES LABELS "timing" TIMEOUT 60)

# The OpenCV baseline of the contour scan in bench_vision (optional: the benchmark and its
# precision report are built without it when CMake does not find OpenCV).
find_package(OpenCV QUIET COMPONENTS core imgproc)
if(TARGET bench_vision)
  if(OpenCV_FOUND)
    message(STATUS "bench_vision: OpenCV ${OpenCV_VERSION} found, the Sobel baseline is built")
    target_compile_definitions(bench_vision PRIVATE VISFORCE_HAVE_OPENCV=1)
    target_include_directories(bench_vision SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
    target_link_libraries(bench_vision PRIVATE opencv_core opencv_imgproc)
  else()
    message(STATUS "bench_vision: OpenCV (core, imgproc) not found, the Sobel baseline is not built (optional: apt-get install libopencv-dev)")
  endif()
endif()

# Every partition step of step_kernels.hpp, in wall time.
if(TARGET bench_steps)
  target_link_libraries(bench_steps PRIVATE visforce_step_kernels)
endif()

# The emulator's world (plant and sensors).
if(TARGET bench_world)
  target_link_libraries(bench_world PRIVATE visforce_emu_plant visforce_emu_camera visforce_emu_ft_noise)
endif()

add_executable(callgrind_steps callgrind_steps.cpp)
target_compile_options(callgrind_steps PRIVATE ${VISFORCE_HOST_CXX_FLAGS})
target_link_libraries(callgrind_steps PRIVATE visforce_step_kernels visforce_tff visforce_hal_schunk)
add_test(NAME timing.callgrind_steps.smoke COMMAND callgrind_steps isef_scan 3)
set_tests_properties(timing.callgrind_steps.smoke PROPERTIES LABELS "timing" TIMEOUT 60)

# Instruction budgets (label `timing`): each step's instruction count under callgrind, per step,
# against test/timing/instruction_budgets.json (tools/scripts/callgrind_budget.py; the rule and
# how to read the output are in docs/timing.md). The budgets are for this compiler and build type
# (GCC, RelWithDebInfo: the host preset); other builds skip, as do the sanitizer presets
# (valgrind cannot run sanitized binaries) and machines without valgrind.
find_program(VALGRIND_EXECUTABLE valgrind)
set(VISFORCE_BUDGET_SKIP "")
if(VISFORCE_SANITIZER)
  set(VISFORCE_BUDGET_SKIP "SKIPPED: instruction budgets are not measured under a sanitizer (VISFORCE_SANITIZER=${VISFORCE_SANITIZER}); use the host preset")
elseif(NOT VALGRIND_EXECUTABLE)
  set(VISFORCE_BUDGET_SKIP "SKIPPED: valgrind not found; install valgrind to check the instruction budgets")
elseif(NOT CMAKE_CXX_COMPILER_ID STREQUAL "GNU" OR NOT CMAKE_BUILD_TYPE STREQUAL "RelWithDebInfo")
  set(VISFORCE_BUDGET_SKIP "SKIPPED: the instruction budgets are for GCC RelWithDebInfo (the host preset), not ${CMAKE_CXX_COMPILER_ID} ${CMAKE_BUILD_TYPE}")
endif()

# visforce_instruction_budget(<step> ITERATIONS <n> COMMAND <driver> <args with {n}>...)
function(visforce_instruction_budget step)
  cmake_parse_arguments(B "" "ITERATIONS" "COMMAND" ${ARGN})
  set(name timing.instructions.${step})
  if(VISFORCE_BUDGET_SKIP)
    add_test(NAME ${name} COMMAND ${CMAKE_COMMAND} -E echo "${VISFORCE_BUDGET_SKIP}")
    set_tests_properties(${name} PROPERTIES LABELS "timing" SKIP_REGULAR_EXPRESSION "SKIPPED:")
    return()
  endif()
  add_test(NAME ${name}
    COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tools/scripts/callgrind_budget.py
            --budgets ${CMAKE_CURRENT_SOURCE_DIR}/instruction_budgets.json --step ${step}
            --iterations ${B_ITERATIONS} --valgrind ${VALGRIND_EXECUTABLE} -- ${B_COMMAND})
  set_tests_properties(${name} PROPERTIES LABELS "timing" TIMEOUT 120 SKIP_RETURN_CODE 77)
endfunction()

set(task_file ${PROJECT_SOURCE_DIR}/test/fuzz/corpus/tff_parser/planar_contour_following.task)
visforce_instruction_budget(fk ITERATIONS 1000 COMMAND $<TARGET_FILE:callgrind_steps> fk {n})
visforce_instruction_budget(kinematics ITERATIONS 1000 COMMAND $<TARGET_FILE:callgrind_steps> kinematics {n})
visforce_instruction_budget(dls_solve ITERATIONS 200 COMMAND $<TARGET_FILE:callgrind_steps> dls_solve {n})
visforce_instruction_budget(dls_solve_damped ITERATIONS 200 COMMAND $<TARGET_FILE:callgrind_steps> dls_solve_damped {n})
visforce_instruction_budget(task_twist ITERATIONS 200 COMMAND $<TARGET_FILE:callgrind_steps> task_twist {n})
visforce_instruction_budget(force_pipeline ITERATIONS 1000 COMMAND $<TARGET_FILE:callgrind_steps> force_pipeline {n})
visforce_instruction_budget(schunk_cycle ITERATIONS 1000 COMMAND $<TARGET_FILE:callgrind_steps> schunk_cycle {n})
visforce_instruction_budget(hybrid_controller ITERATIONS 1000
  COMMAND $<TARGET_FILE:callgrind_steps> hybrid_controller {n} ${task_file})
visforce_instruction_budget(safety_check ITERATIONS 1000 COMMAND $<TARGET_FILE:callgrind_steps> safety_check {n})
visforce_instruction_budget(stage_monitor ITERATIONS 1000 COMMAND $<TARGET_FILE:callgrind_steps> stage_monitor {n})
visforce_instruction_budget(isef_scan ITERATIONS 100 COMMAND $<TARGET_FILE:callgrind_steps> isef_scan {n})
visforce_instruction_budget(tangent_fit ITERATIONS 1000 COMMAND $<TARGET_FILE:callgrind_steps> tangent_fit {n})
visforce_instruction_budget(contour_geometry ITERATIONS 1000 COMMAND $<TARGET_FILE:callgrind_steps> contour_geometry {n})
visforce_instruction_budget(curvature ITERATIONS 1000 COMMAND $<TARGET_FILE:callgrind_steps> curvature {n})
visforce_instruction_budget(vision_step ITERATIONS 100
  COMMAND $<TARGET_FILE:bench_vision> --callgrind=vision_step --iterations={n})
visforce_instruction_budget(relative_area ITERATIONS 10
  COMMAND $<TARGET_FILE:bench_vision> --callgrind=relarea --iterations={n})

# The budget check must catch a step over its budget: fk against a budget of 100 instructions.
if(NOT VISFORCE_BUDGET_SKIP)
  file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/too_tight_budgets.json
    "{\"steps\": {\"fk\": {\"what\": \"fk with a budget it cannot meet\", \"measured\": 80, \"budget\": 100, \"date\": \"-\"}}}\n")
  add_test(NAME timing.instructions.over_budget_is_caught
    COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tools/scripts/callgrind_budget.py
            --budgets ${CMAKE_CURRENT_BINARY_DIR}/too_tight_budgets.json --step fk --iterations 100
            --valgrind ${VALGRIND_EXECUTABLE} -- $<TARGET_FILE:callgrind_steps> fk {n})
  set_tests_properties(timing.instructions.over_budget_is_caught PROPERTIES
    LABELS "timing" TIMEOUT 120 WILL_FAIL TRUE)
endif()

# ---- Recorded inputs (docs/timing.md, "Recorded inputs" and "Processor in the loop") ----
# The fixture records the partitions' I/O of the first 16 s of sine_feedforward with the
# emulator (a fresh recording on every test run; about 6 MB, 0.3 s); the host replay must
# reproduce the emulator's outputs to the bit; the instruction budgets and the benchmark of the
# control and vision steps run on it.
set(pil_recording ${CMAKE_CURRENT_BINARY_DIR}/pil_recording)
add_test(NAME timing.pil_record
  COMMAND visforce-emu run ${PROJECT_SOURCE_DIR}/host_emu/scenarios/sine_feedforward.toml
          --out ${CMAKE_CURRENT_BINARY_DIR}/pil_run --set scenario.duration_s=16 --no-plots --quiet
          --record-io ${pil_recording})
set_tests_properties(timing.pil_record PROPERTIES LABELS "timing" TIMEOUT 120 FIXTURES_SETUP pil_recording)
add_test(NAME timing.pil_host_replay
  COMMAND visforce-replay ${pil_recording} --out ${CMAKE_CURRENT_BINARY_DIR}/pil_host_replay)
set_tests_properties(timing.pil_host_replay PROPERTIES LABELS "timing" TIMEOUT 120
  FIXTURES_REQUIRED pil_recording FIXTURES_SETUP pil_host_replay)
add_test(NAME timing.pil_host_replay_matches_emulator
  COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tools/scripts/pil_compare.py
          --reference ${pil_recording} --candidate ${CMAKE_CURRENT_BINARY_DIR}/pil_host_replay --tolerance 0
          --min-control 1000 --min-vision 250)
set_tests_properties(timing.pil_host_replay_matches_emulator PROPERTIES LABELS "timing" TIMEOUT 120
  FIXTURES_REQUIRED "pil_recording;pil_host_replay")
# The comparer must notice a different run: the same 16 s with another noise seed.
add_test(NAME timing.pil_record_other_seed
  COMMAND visforce-emu run ${PROJECT_SOURCE_DIR}/host_emu/scenarios/sine_feedforward.toml
          --out ${CMAKE_CURRENT_BINARY_DIR}/pil_run_seed2 --set scenario.duration_s=16 --seed 2 --no-plots --quiet
          --record-io ${CMAKE_CURRENT_BINARY_DIR}/pil_recording_seed2)
set_tests_properties(timing.pil_record_other_seed PROPERTIES LABELS "timing" TIMEOUT 120
  FIXTURES_SETUP pil_recording_seed2)
add_test(NAME timing.pil_compare_rejects_another_run
  COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tools/scripts/pil_compare.py
          --reference ${pil_recording} --candidate ${CMAKE_CURRENT_BINARY_DIR}/pil_recording_seed2)
set_tests_properties(timing.pil_compare_rejects_another_run PROPERTIES LABELS "timing" TIMEOUT 120
  FIXTURES_REQUIRED "pil_recording;pil_recording_seed2" PASS_REGULAR_EXPRESSION "pil_compare: FAIL")

add_executable(callgrind_replay callgrind_replay.cpp)
target_compile_options(callgrind_replay PRIVATE ${VISFORCE_HOST_CXX_FLAGS})
target_include_directories(callgrind_replay PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(callgrind_replay PRIVATE visforce_hal_replay visforce_skills)
if(TARGET bench_replay)
  target_include_directories(bench_replay PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(bench_replay PRIVATE visforce_hal_replay)
  set_tests_properties(timing.bench_replay.smoke PROPERTIES FIXTURES_REQUIRED pil_recording
    ENVIRONMENT VISFORCE_PIL_RECORDING=${pil_recording})
endif()
# The steps of the contour following (the main subtask runs from 7.45 s): 800 control and 200
# vision steps from 7.5 s on.
visforce_instruction_budget(control_step_recorded ITERATIONS 800
  COMMAND $<TARGET_FILE:callgrind_replay> ${pil_recording} control {n} --from-s 7.5)
visforce_instruction_budget(vision_step_recorded ITERATIONS 200
  COMMAND $<TARGET_FILE:callgrind_replay> ${pil_recording} vision {n} --from-s 7.5)
set_tests_properties(timing.instructions.control_step_recorded timing.instructions.vision_step_recorded
  PROPERTIES FIXTURES_REQUIRED pil_recording)
