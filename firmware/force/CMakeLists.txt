visforce_firmware_module(visforce_force
  SOURCES
    force_pipeline.cpp
  DEPENDS visforce_robot)
