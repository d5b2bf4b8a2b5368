# POSIX backends: in-process and Unix-socket virtual CAN buses, SocketCAN (skips without kernel
# CAN), candump logs, clock and periodic activation.
visforce_unit_test(unit_hal_posix
  SOURCES
    test_inproc_bus.cpp
    test_unix_bus.cpp
    test_candump.cpp
    test_socketcan.cpp
    test_periodic.cpp
  DEPENDS visforce_hal_posix)
