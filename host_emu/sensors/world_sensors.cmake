# The world's sensors (docs/emulator.md): the camera renderer and the F/T noise model. Included
# by host_emu/sensors/CMakeLists.txt, next to the SCHUNK sensor node.
visforce_host_library(visforce_emu_camera
  SOURCES
    ${CMAKE_CURRENT_LIST_DIR}/camera_models.cpp
    ${CMAKE_CURRENT_LIST_DIR}/camera_renderer.cpp
    ${CMAKE_CURRENT_LIST_DIR}/grey_noise.cpp
    ${CMAKE_CURRENT_LIST_DIR}/outline_tessellation.cpp
  DEPENDS visforce_emu_plant visforce_core
  INCLUDES ${PROJECT_SOURCE_DIR}/host_emu)

visforce_host_library(visforce_emu_ft_noise
  SOURCES
    ${CMAKE_CURRENT_LIST_DIR}/ft_noise.cpp
  DEPENDS visforce_core
  INCLUDES ${PROJECT_SOURCE_DIR}/host_emu)
