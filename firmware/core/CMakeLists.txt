visforce_firmware_module(visforce_core
  SOURCES
    frames.cpp
    status.cpp)
