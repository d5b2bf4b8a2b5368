visforce_unit_test(unit_force
  SOURCES
    test_force_pipeline.cpp
  DEPENDS visforce_force)
