# The emulator's runner (docs/emulator.md, "The runner"): scenario loader, emulated HAL, world
# integration, lockstep and real-time schedulers, telemetry writer, summary; and the CLI.
find_package(tomlplusplus REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)

visforce_host_library(visforce_emu_runner
  SOURCES
    scenario.cpp
    start_pose.cpp
    world.cpp
    part_workpiece.cpp
    emu_hal.cpp
    firmware_setup.cpp
    recorder.cpp
    frame_log.cpp
    skill_settings.cpp
    run.cpp
    sweep.cpp
    process_pool.cpp
    whole_file.cpp
    fault_schedule.cpp
    run_invariants.cpp
    campaign.cpp
  INCLUDES ${PROJECT_SOURCE_DIR}/host_emu
  DEPENDS visforce_partitions visforce_skills visforce_emu_plant visforce_emu_outlines visforce_emu_camera visforce_emu_ft_noise
          visforce_emu_schunk_node visforce_emu_faults visforce_hal_posix visforce_emu_pil visforce_pgm tomlplusplus::tomlplusplus
          nlohmann_json::nlohmann_json Threads::Threads)
target_compile_definitions(visforce_emu_runner PRIVATE VISFORCE_SCRIPTS_DIR="${PROJECT_SOURCE_DIR}/tools/scripts"
                                                   VISFORCE_SCENARIOS_DIR="${PROJECT_SOURCE_DIR}/host_emu/scenarios")

visforce_host_executable(visforce-emu
  SOURCES main.cpp
  DEPENDS visforce_emu_runner CLI11::CLI11)
