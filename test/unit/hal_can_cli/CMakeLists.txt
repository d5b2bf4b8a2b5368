# `visforce can dump` / `visforce can play` on the userspace virtual bus: play -> dump round trip
# of every frame kind, replay timing, malformed lines, timeouts and usage errors.
foreach(case round_trip timing malformed timeout usage)
  add_test(NAME visforce_can_cli.${case}
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_can_cli.py $<TARGET_FILE:visforce> ${case})
  set_tests_properties(visforce_can_cli.${case} PROPERTIES LABELS tools TIMEOUT 60)
endforeach()
