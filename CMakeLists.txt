cmake_minimum_required(VERSION 3.25)

project(visforce
  VERSION 0.1.0
  DESCRIPTION "Integrated vision/force servoing in the task frame formalism"
  LANGUAGES C CXX ASM)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

# Every executable of a preset lands in build/<preset>/bin.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

list(APPEND CMAKE_MODULE_PATH ${PROJECT_SOURCE_DIR}/tools/cmake)

# VISFORCE_BOARDS lists the board folders under hal/board/ that a cross build produces images
# for; the first is the one the target tests boot (QEMU). Empty on the host.
set(VISFORCE_BOARDS "" CACHE STRING "Board folders under hal/board/ (cross builds only)")
if(CMAKE_CROSSCOMPILING AND NOT VISFORCE_BOARDS)
  message(FATAL_ERROR "A cross build needs -DVISFORCE_BOARDS=<folder under hal/board/>[;...]")
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
# Debian's python3 carries numpy/matplotlib (python3-numpy, python3-matplotlib); prefer it.
if(NOT Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 REQUIRED COMPONENTS Interpreter)

include(VisforceRules)

add_subdirectory(firmware)
add_subdirectory(hal)

if(CMAKE_CROSSCOMPILING)
  add_subdirectory(hal/board/cortex_m7)
  foreach(board IN LISTS VISFORCE_BOARDS)
    add_subdirectory(hal/board/${board})
  endforeach()
  enable_testing()
  add_subdirectory(test/target)
else()
  enable_testing()
  add_subdirectory(host_emu)
  add_subdirectory(tools)
  add_subdirectory(test)
endif()
