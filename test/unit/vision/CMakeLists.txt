visforce_unit_test(unit_vision
  SOURCES
    synthetic_image.cpp
    test_alignment.cpp
    test_camera_geometry.cpp
    test_contour.cpp
    test_corner.cpp
    test_image.cpp
    test_isef.cpp
    test_relative_area.cpp
    test_exposure_check.cpp
  DEPENDS visforce_vision)
