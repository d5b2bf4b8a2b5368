# firmware/: the static, exception-free core. One folder per module; each folder's
# CMakeLists.txt declares its library with visforce_firmware_module() (tools/cmake/VisforceRules.cmake).
# Dependency direction (a module may use only those to its left):
#   core -> rt -> robot -> force -> vision -> path -> tff -> safety -> skills -> partitions
# (safety also uses the firmware-side HAL drivers' types: hal/schunk, hal/kuka361)
foreach(module core rt robot force vision path tff safety skills partitions)
  add_subdirectory(${module})
endforeach()

visforce_firmware_rules_check()
visforce_firmware_header_check()

# Everything in the core, for consumers that want all of it (benchmarks, the emulator, tools).
add_library(visforce_firmware_all INTERFACE)
foreach(module core rt robot force vision path tff safety skills partitions)
  target_link_libraries(visforce_firmware_all INTERFACE visforce_${module})
endforeach()
