visforce_unit_test(unit_hal_interfaces
  SOURCES test_interfaces.cpp
  DEPENDS visforce_hal_interfaces)
