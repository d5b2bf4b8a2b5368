find_package(Threads REQUIRED)
visforce_unit_test(unit_rt
  SOURCES
    test_mailboxes.cpp
    test_stage_monitor.cpp
  DEPENDS visforce_rt Threads::Threads)
