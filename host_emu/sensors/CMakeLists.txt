# Sensor models of the emulator (include root host_emu/, namespace visforce::emu). The SCHUNK
# FT 450/45 node speaks the real ATI NETCANOEM protocol on any hal::CanPort (in-process bus,
# Unix-socket bus, SocketCAN).
visforce_host_library(visforce_emu_schunk_node
  SOURCES schunk_node.cpp
  INCLUDES ${PROJECT_SOURCE_DIR}/host_emu
  DEPENDS visforce_hal_schunk visforce_hal_posix)

# Camera renderer and F/T noise model (world sensors).
include(world_sensors.cmake)
