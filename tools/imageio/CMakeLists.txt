# PGM (P5) image I/O for the host tools and tests.
visforce_host_library(visforce_pgm
  SOURCES pgm.cpp
  DEPENDS visforce_vision
  INCLUDES ${CMAKE_CURRENT_SOURCE_DIR})
