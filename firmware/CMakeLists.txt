# firmware/: the static, exception-free core. One folder per module; each folder's
# CMakeLists.txt declares its library with visforce_firmware_module() (tools/cmake/VisforceRules.cmake).
# Dependency direction (a module may use only those to its left):
#   core -> rt -> robot -> force -> vision -> path -> tff -> skills -> partitions
foreach(module core rt robot force vision path tff skills partitions)
  add_subdirectory(${module})
endforeach()

visforce_firmware_rules_check()
visforce_firmware_header_check()
