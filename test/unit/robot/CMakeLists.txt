visforce_unit_test(unit_robot
  SOURCES
    test_joint_velocity.cpp
    test_kuka361.cpp
  DEPENDS visforce_robot)
