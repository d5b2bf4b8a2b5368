# The emulator's runner: scenario loader and overrides, outputs and summary, drops, determinism.
visforce_unit_test(unit_emu_runner
  SOURCES test_scenario_loader.cpp test_run_outputs.cpp test_timing_injection.cpp test_part_workpieces.cpp test_sweep.cpp test_fixed_format.cpp
  DEPENDS visforce_emu_runner)
target_include_directories(unit_emu_runner PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
# The sweep test runs the real command line.
target_compile_definitions(unit_emu_runner PRIVATE VISFORCE_EMU_BINARY="$<TARGET_FILE:visforce-emu>")
add_dependencies(unit_emu_runner visforce-emu)
