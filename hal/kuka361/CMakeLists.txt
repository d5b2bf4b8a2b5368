# KUKA IR 361 analogue I/O: drive volts <-> joint velocity, encoder ticks <-> joint angle, and the
# enable / brake / stop sequencing.
visforce_hal_module(visforce_hal_kuka361
  SOURCES
    scaling.cpp
    drives.cpp
  DEPENDS visforce_hal_interfaces visforce_core)
