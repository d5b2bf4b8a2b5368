visforce_unit_test(unit_contour_fit
  SOURCES test_contour_models.cpp ${PROJECT_SOURCE_DIR}/test/unit/vision/synthetic_image.cpp
  DEPENDS visforce_contour_fit)
target_include_directories(unit_contour_fit PRIVATE ${PROJECT_SOURCE_DIR}/test/unit/vision)
