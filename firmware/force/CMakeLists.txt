visforce_firmware_module(visforce_force
  DEPENDS visforce_robot)
