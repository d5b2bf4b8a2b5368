visforce_firmware_module(visforce_path
  DEPENDS visforce_vision)
