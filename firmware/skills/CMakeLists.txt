visforce_firmware_module(visforce_skills
  SOURCES
    double_contact.cpp
    contour_following.cpp
    corner.cpp
    alignment.cpp
    guarded_approach.cpp
    edge_features.cpp
    cruise_speed.cpp
    probe_distance.cpp
    hooks.cpp
  DEPENDS visforce_tff visforce_path visforce_robot)
