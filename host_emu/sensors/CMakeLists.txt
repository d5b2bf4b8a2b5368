include(world_sensors.cmake)
