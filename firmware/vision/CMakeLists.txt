visforce_firmware_module(visforce_vision
  SOURCES
    alignment_features.cpp
    camera_model.cpp
    contour_geometry.cpp
    contour_scanner.cpp
    corner_detector.cpp
    curvature.cpp
    exposure_check.cpp
    isef.cpp
    relative_area.cpp
  DEPENDS visforce_core)
