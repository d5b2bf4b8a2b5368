visforce_firmware_module(visforce_rt
  DEPENDS visforce_core)
