visforce_unit_test(unit_emu_plant
  SOURCES
    test_contour.cpp
    test_sine_reference.cpp
    test_parametric_segment.cpp
    test_workpieces.cpp
    test_contact.cpp
    test_joint_servo.cpp
  DEPENDS visforce_emu_plant)
