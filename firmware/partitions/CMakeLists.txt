visforce_firmware_module(visforce_partitions
  SOURCES
    control_partition.cpp
    vision_partition.cpp
  DEPENDS visforce_core)
