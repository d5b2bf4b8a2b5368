visforce_unit_test(unit_hal_replay
  SOURCES test_replay_hal.cpp
  DEPENDS visforce_hal_replay visforce_skills)
