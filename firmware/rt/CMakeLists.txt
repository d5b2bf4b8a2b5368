visforce_firmware_module(visforce_rt
  SOURCES
    mailbox.cpp
  DEPENDS visforce_core)
