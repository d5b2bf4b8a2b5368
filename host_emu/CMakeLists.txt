# host_emu/: the POSIX emulator (plant, sensors, scenarios, runner). Filled in by the emulator work.
add_subdirectory(plant)
add_subdirectory(sensors)
