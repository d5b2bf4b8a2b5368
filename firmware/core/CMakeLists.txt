visforce_firmware_module(visforce_core
  SOURCES
    frames.cpp
    least_squares.cpp
    status.cpp)
