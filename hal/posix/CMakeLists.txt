# Host-only backends (exceptions and the standard library allowed): the in-process and
# Unix-socket virtual CAN buses, SocketCAN, candump logs, the POSIX clock and periodic threads.
find_package(Threads REQUIRED)
visforce_host_library(visforce_hal_posix
  SOURCES
    inproc_can_bus.cpp
    unix_can_bus.cpp
    socketcan_port.cpp
    candump.cpp
    posix_clock.cpp
    periodic.cpp
    memory_lock.cpp
    pausable_time.cpp
    cpu_affinity.cpp
  INCLUDES ${PROJECT_SOURCE_DIR}
  DEPENDS visforce_hal_interfaces Threads::Threads)
