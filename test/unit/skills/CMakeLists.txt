visforce_unit_test(unit_skills
  SOURCES
    test_double_contact.cpp
    test_contour_loop.cpp
  DEPENDS visforce_skills)
