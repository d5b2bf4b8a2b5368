visforce_unit_test(unit_skills
  SOURCES
    scene_render.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/../vision/synthetic_image.cpp
    test_double_contact.cpp
    test_contour_loop.cpp
    test_alignment.cpp
    test_corner.cpp
    test_guarded_edge.cpp
    test_cruise_speed.cpp
  DEPENDS visforce_skills)
target_include_directories(unit_skills PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/../vision)
