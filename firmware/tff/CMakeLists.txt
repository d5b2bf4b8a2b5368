visforce_firmware_module(visforce_tff
  DEPENDS visforce_force)
