visforce_unit_test(unit_hal_replay
  SOURCES test_replay_hal.cpp
  DEPENDS visforce_hal_replay visforce_skills)
# The replay devices are firmware classes, built without RTTI: UBSan's vptr check (host-asan)
# cannot judge this RTTI-enabled test's calls on them through their HAL interfaces.
target_compile_options(unit_hal_replay PRIVATE -fno-sanitize=vptr)
