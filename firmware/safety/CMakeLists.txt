# The safety supervisor of the control partition (docs/safety.md): limits, trips with named
# reasons, the latch and the stop response.
visforce_firmware_module(visforce_safety
  SOURCES
    trip.cpp
    supervisor.cpp
    stop.cpp
  DEPENDS visforce_robot visforce_tff visforce_hal_schunk visforce_hal_kuka361)
