visforce_firmware_module(visforce_partitions
  SOURCES
    messages.cpp
    skill_registry.cpp
    pose_history.cpp
    contour_features.cpp
    control_partition.cpp
    vision_partition.cpp
  DEPENDS visforce_core visforce_rt visforce_robot visforce_force visforce_vision visforce_tff
          visforce_skills visforce_hal_interfaces visforce_hal_kuka361 visforce_hal_schunk)
