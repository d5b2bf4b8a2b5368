visforce_firmware_module(visforce_path
  SOURCES path_log.cpp matching.cpp feedforward.cpp speed_preview.cpp
  DEPENDS visforce_vision)
