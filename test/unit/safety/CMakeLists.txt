visforce_unit_test(unit_safety
  SOURCES
    test_supervisor.cpp
  DEPENDS visforce_safety)
