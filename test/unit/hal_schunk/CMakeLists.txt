visforce_unit_test(unit_hal_schunk
  SOURCES
    test_protocol.cpp
  DEPENDS visforce_hal_schunk visforce_emu_schunk_node visforce_hal_posix)
