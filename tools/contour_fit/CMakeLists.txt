# Appendix B contour models (host-side analysis behind `visforce contour-fit`).
visforce_host_library(visforce_contour_fit
  SOURCES contour_models.cpp
  DEPENDS visforce_vision
  INCLUDES ${CMAKE_CURRENT_SOURCE_DIR})
