visforce_unit_test(unit_hal_stm32h743
  SOURCES test_stm32h743.cpp
  DEPENDS visforce_hal_stm32h743_logic)
