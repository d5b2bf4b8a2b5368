visforce_unit_test(unit_path
  SOURCES
    test_path_log.cpp
    test_matching.cpp
    test_feedforward.cpp
    test_speed_preview.cpp
  DEPENDS visforce_path)
