visforce_unit_test(unit_tff
  SOURCES
    test_text.cpp
    test_parser_golden.cpp
    test_parser_errors.cpp
    test_controller.cpp
    test_sequencer.cpp
    test_loop_analysis.cpp
    test_arc_simulation.cpp
  DEPENDS visforce_tff)
target_include_directories(unit_tff PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
