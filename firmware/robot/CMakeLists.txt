visforce_firmware_module(visforce_robot
  DEPENDS visforce_core)
