# SCHUNK FT 450/45 over CAN (ATI NETCANOEM): protocol encode/decode and the sensor driver.
visforce_hal_module(visforce_hal_schunk
  SOURCES
    protocol.cpp
    driver.cpp
  DEPENDS visforce_hal_interfaces visforce_core)
