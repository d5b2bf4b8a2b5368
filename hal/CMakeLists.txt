# hal/: the only door between the core and the world.
#   include/visforce/hal/  interfaces the core sees (no implementation)
#   kuka361/, schunk/      firmware-side drivers, built under the core's rules (also on the board)
#   posix/                 host backends: SocketCAN, userspace virtual CAN, clock, periodic threads
#   board/<name>/          board support, added by the top level for cross builds only
visforce_hal_module(visforce_hal_interfaces
  DEPENDS visforce_core)

add_subdirectory(kuka361)
add_subdirectory(schunk)
if(NOT CMAKE_CROSSCOMPILING)
  add_subdirectory(posix)
endif()
