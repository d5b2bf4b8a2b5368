# host_emu/: the POSIX emulator: plant (robot, tool, contact, workpieces), sensors (camera
# renderer, F/T noise, SCHUNK node on virtual CAN), scenarios and the runner.
add_subdirectory(plant)
add_subdirectory(sensors)
