visforce_firmware_module(visforce_vision
  DEPENDS visforce_core)
