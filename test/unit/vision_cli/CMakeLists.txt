# CLI tests: `visforce vision`, `contour-fit` and `calib hand-eye` on generated inputs.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
set(_vf_cli_data ${CMAKE_CURRENT_BINARY_DIR}/data)
add_test(NAME tools.vision_cli.inputs
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/make_inputs.py ${_vf_cli_data})
set_tests_properties(tools.vision_cli.inputs PROPERTIES FIXTURES_SETUP vision_cli_inputs LABELS "unit;cli" TIMEOUT 300)
add_test(NAME tools.vision_cli
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_vision_cli.py)
set_tests_properties(tools.vision_cli PROPERTIES
  FIXTURES_REQUIRED vision_cli_inputs
  LABELS "unit;cli"
  TIMEOUT 300
  ENVIRONMENT "VISFORCE_BIN=$<TARGET_FILE:visforce>;VISFORCE_CLI_DATA=${_vf_cli_data}")
