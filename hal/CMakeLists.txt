# hal/: the only door between the core and the world.
#   include/visforce/hal/  interfaces the core sees (and header-only generic parts: frame buffers,
#                          deadline watchdog, manual clock)
#   kuka361/, schunk/      firmware-side drivers, built under the core's rules (also on the board)
#   posix/                 host backends: SocketCAN, userspace virtual CAN, clock, periodic threads
#   board/<name>/          board support, added by the top level for cross builds only; the pure,
#                          register-free parts of the STM32H743 drivers are built here so the host
#                          tests can check them
visforce_hal_module(visforce_hal_interfaces
  DEPENDS visforce_core)

add_subdirectory(kuka361)
add_subdirectory(schunk)
add_subdirectory(replay)
if(NOT CMAKE_CROSSCOMPILING)
  add_subdirectory(posix)
endif()

visforce_hal_module(visforce_hal_stm32h743_logic
  SOURCES
    board/stm32h743/fdcan_layout.cpp
    board/stm32h743/ad5754r.cpp
  DEPENDS visforce_hal_interfaces visforce_core)

# Every firmware-side HAL header compiled on its own under the firmware flags (the source rules
# cover these folders through VISFORCE_RULES_DIRS in tools/cmake/VisforceRules.cmake).
visforce_header_check(visforce_hal_header_check
  ROOT ${PROJECT_SOURCE_DIR}/hal
  GLOBS
    ${PROJECT_SOURCE_DIR}/hal/include/visforce/hal/*.hpp
    ${PROJECT_SOURCE_DIR}/hal/schunk/*.hpp
    ${PROJECT_SOURCE_DIR}/hal/kuka361/*.hpp
    ${PROJECT_SOURCE_DIR}/hal/replay/*.hpp
    # register-free parts only: the drivers themselves need the Cortex-M7 (cross build)
    ${PROJECT_SOURCE_DIR}/hal/board/stm32h743/fdcan_layout.hpp
    ${PROJECT_SOURCE_DIR}/hal/board/stm32h743/ad5754r.hpp)
