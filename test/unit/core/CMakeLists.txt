visforce_unit_test(unit_core
  SOURCES
    test_butterworth.cpp
    test_frames.cpp
    test_least_squares.cpp
    test_status.cpp
  DEPENDS visforce_core)
