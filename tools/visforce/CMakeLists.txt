# The visforce CLI. Every cmd_*.cpp here is a subcommand that registers itself.
find_package(CLI11 REQUIRED)
file(GLOB subcommands CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cmd_*.cpp)
visforce_host_executable(visforce
  SOURCES main.cpp ${subcommands}
  DEPENDS CLI11::CLI11 visforce_core visforce_tff visforce_hal_posix)
target_include_directories(visforce PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(visforce PRIVATE VISFORCE_VERSION_STRING="${PROJECT_VERSION}")
target_link_libraries(visforce PRIVATE visforce_robot)
# vision, contour-fit and calib subcommands
target_link_libraries(visforce PRIVATE visforce_vision visforce_pgm visforce_contour_fit visforce_calib)
target_compile_definitions(visforce PRIVATE VISFORCE_SCRIPTS_DIR="${PROJECT_SOURCE_DIR}/tools/scripts")

# CLI tests: run the built binary and check its output and exit codes.
add_subdirectory(tests)
