visforce_firmware_module(visforce_rt
  SOURCES
    mailbox.cpp
    stage_monitor.cpp
  DEPENDS visforce_core)
