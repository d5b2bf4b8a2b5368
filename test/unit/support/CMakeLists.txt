visforce_unit_test(unit_support
  SOURCES
    test_no_allocation.cpp)
