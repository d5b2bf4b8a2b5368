# Host-only backends (exceptions and the standard library allowed).
add_library(visforce_hal_posix INTERFACE)
target_link_libraries(visforce_hal_posix INTERFACE visforce_hal_interfaces)
