# SCHUNK protocol and driver, with the sensor node on the in-process bus, and the fuzz harness
# (the libFuzzer target's source is compiled in so its seed corpus replays under every preset).
visforce_unit_test(unit_hal_schunk
  SOURCES
    test_protocol.cpp
    test_driver.cpp
    test_frame_fuzz.cpp
    ${PROJECT_SOURCE_DIR}/test/fuzz/fuzz_schunk_frames.cpp
  DEPENDS visforce_hal_schunk visforce_emu_schunk_node visforce_hal_posix)
