# Fault injection of the emulator (docs/emulator.md, "Fault injection"; docs/user-guide.md,
# "Faults"): the kinds and their syntax (fault_spec), and one injector per place a fault occurs:
# the virtual CAN bus, the SCHUNK node's gauges, the camera and grabber, the encoders.
find_package(nlohmann_json REQUIRED)
visforce_host_library(visforce_emu_faults
  SOURCES
    fault_spec.cpp
    fault_consequences.cpp
    can_faults.cpp
    ft_faults.cpp
    camera_faults.cpp
    encoder_faults.cpp
    fault_injector.cpp
  INCLUDES ${PROJECT_SOURCE_DIR}/host_emu ${PROJECT_SOURCE_DIR}
  DEPENDS visforce_emu_schunk_node visforce_hal_posix visforce_core nlohmann_json::nlohmann_json)
