visforce_unit_test(unit_emu_sensors
  SOURCES
    test_camera_renderer.cpp
    test_renderer_equality.cpp
    test_ft_noise.cpp
  DEPENDS visforce_emu_camera visforce_emu_ft_noise visforce_emu_outlines)
