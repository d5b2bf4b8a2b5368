# The partitions with test doubles of the HAL (the SCHUNK node of the emulator on an in-process
# CAN bus, recording outputs) and images from the emulator's renderer.
visforce_unit_test(unit_partitions
  SOURCES test_control_partition.cpp test_control_safety.cpp test_vision_partition.cpp
  DEPENDS visforce_partitions visforce_emu_schunk_node visforce_emu_camera visforce_hal_posix)
target_include_directories(unit_partitions PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
