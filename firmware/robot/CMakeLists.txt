visforce_firmware_module(visforce_robot
  SOURCES
    joint_velocity.cpp
    kuka361.cpp
  DEPENDS visforce_core)
