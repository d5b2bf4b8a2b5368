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
if(NOT CMAKE_CROSSCOMPILING)
  add_subdirectory(posix)
endif()

visforce_hal_module(visforce_hal_stm32h743_logic
  SOURCES
    board/stm32h743/fdcan_layout.cpp
    board/stm32h743/ad5754r.cpp
  DEPENDS visforce_hal_interfaces visforce_core)

# The core's source rules for the STM32H743 drivers too (hal/include, kuka361 and schunk are
# checked with firmware/), and every firmware-side HAL header compiled on its own under the
# firmware flags.
set(_vf_board_rules_dir ${PROJECT_SOURCE_DIR}/hal/board/stm32h743)
file(GLOB _vf_board_sources CONFIGURE_DEPENDS ${_vf_board_rules_dir}/*.hpp ${_vf_board_rules_dir}/*.cpp)
add_custom_command(
  OUTPUT ${CMAKE_BINARY_DIR}/hal_board_rules.stamp
  COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tools/scripts/check_firmware_rules.py ${_vf_board_rules_dir}
  COMMAND ${CMAKE_COMMAND} -E touch ${CMAKE_BINARY_DIR}/hal_board_rules.stamp
  DEPENDS ${_vf_board_sources} ${PROJECT_SOURCE_DIR}/tools/scripts/check_firmware_rules.py
  COMMENT "Checking hal/board/stm32h743 against the core's rules"
  VERBATIM)
add_custom_target(visforce_hal_board_rules ALL DEPENDS ${CMAKE_BINARY_DIR}/hal_board_rules.stamp)

file(GLOB _vf_hal_headers CONFIGURE_DEPENDS
  ${PROJECT_SOURCE_DIR}/hal/include/visforce/hal/*.hpp
  ${PROJECT_SOURCE_DIR}/hal/schunk/*.hpp
  ${PROJECT_SOURCE_DIR}/hal/kuka361/*.hpp
  ${PROJECT_SOURCE_DIR}/hal/board/stm32h743/fdcan_layout.hpp
  ${PROJECT_SOURCE_DIR}/hal/board/stm32h743/ad5754r.hpp)
set(_vf_hal_header_sources)
foreach(h IN LISTS _vf_hal_headers)
  file(RELATIVE_PATH rel ${PROJECT_SOURCE_DIR}/hal ${h})
  string(MAKE_C_IDENTIFIER ${rel} id)
  set(src ${CMAKE_BINARY_DIR}/hal_header_check/${id}.cpp)
  set(content "#include \"${h}\"\n")
  if(EXISTS ${src})
    file(READ ${src} old)
  else()
    set(old "")
  endif()
  if(NOT old STREQUAL content)
    file(WRITE ${src} ${content})
  endif()
  list(APPEND _vf_hal_header_sources ${src})
endforeach()
add_library(visforce_hal_header_check OBJECT ${_vf_hal_header_sources})
target_include_directories(visforce_hal_header_check PRIVATE
  ${PROJECT_SOURCE_DIR}/firmware ${PROJECT_SOURCE_DIR}/hal/include ${PROJECT_SOURCE_DIR}/hal)
target_link_libraries(visforce_hal_header_check PRIVATE visforce_firmware_abi visforce_firmware_flags)
