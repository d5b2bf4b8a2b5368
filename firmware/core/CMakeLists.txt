visforce_firmware_module(visforce_core
  SOURCES
    status.cpp)
