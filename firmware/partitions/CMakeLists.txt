visforce_firmware_module(visforce_partitions
  SOURCES
    messages.cpp
    skill_registry.cpp
    pose_history.cpp
    contour_features.cpp
    control_partition.cpp
    vision_partition.cpp
  DEPENDS visforce_core visforce_rt visforce_robot visforce_force visforce_vision visforce_tff
          visforce_skills visforce_safety visforce_hal_interfaces visforce_hal_kuka361 visforce_hal_schunk)

# skill_registry.cpp includes skills/registry.hpp when it exists (__has_include), which a
# compiler's dependency file cannot record while the header is missing: rebuild it whenever the
# set of skills headers changes.
file(GLOB _vf_skills_headers CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/firmware/skills/*.hpp)
set_source_files_properties(skill_registry.cpp PROPERTIES OBJECT_DEPENDS "${_vf_skills_headers}")
