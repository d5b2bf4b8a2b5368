visforce_unit_test(unit_imageio
  SOURCES test_pgm.cpp
  DEPENDS visforce_pgm)
