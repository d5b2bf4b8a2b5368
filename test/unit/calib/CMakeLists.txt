visforce_unit_test(unit_calib
  SOURCES test_hand_eye.cpp
  DEPENDS visforce_calib)
