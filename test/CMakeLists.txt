# test/: unit (per module), scenario (closed loop in the emulator), timing (budgets,
# benchmarks), fuzz, target (cross build and QEMU; configured by the cortex-m7 preset).
find_package(GTest REQUIRED)
include(GoogleTest)

set(VISFORCE_SANITIZER "" CACHE STRING "Sanitizer of this build (address, thread or empty)")

add_subdirectory(support)
add_subdirectory(unit)
add_subdirectory(tools)
add_subdirectory(timing)
add_subdirectory(fuzz)
add_subdirectory(scenario)
add_subdirectory(fault)

# The skills' scenario tests (test/scenario/skill_scenarios.cmake): `visforce-emu run` + checks.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/scenario/skill_scenarios.cmake)
  include(${CMAKE_CURRENT_SOURCE_DIR}/scenario/skill_scenarios.cmake)
endif()
