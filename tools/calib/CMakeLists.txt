# Hand-eye camera calibration with one calibration point (§3.9.5-3.9.6), host side.
visforce_host_library(visforce_calib
  SOURCES hand_eye.cpp
  DEPENDS visforce_core
  INCLUDES ${CMAKE_CURRENT_SOURCE_DIR})
