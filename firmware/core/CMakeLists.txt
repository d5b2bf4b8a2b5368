visforce_firmware_module(visforce_core
  SOURCES
    butterworth.cpp
    frames.cpp
    least_squares.cpp
    status.cpp)
