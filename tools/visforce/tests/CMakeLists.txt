# CLI tests of the visforce binary (labels unit;cli). cli_test.py CASE BIN runs one case.
set(cli_test ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.py)
foreach(case
    fk_zero fk_matches_numpy fk_sign_options fk_wrong_count fk_not_a_number
    filter_book_coefficients filter_bad_arguments)
  add_test(NAME cli.${case}
    COMMAND ${Python3_EXECUTABLE} ${cli_test} ${case} $<TARGET_FILE:visforce>)
  set_tests_properties(cli.${case} PROPERTIES LABELS "unit;cli" TIMEOUT 60)
endforeach()
