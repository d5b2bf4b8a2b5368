visforce_unit_test(unit_hal_kuka361
  SOURCES test_kuka361.cpp
  DEPENDS visforce_hal_kuka361)
