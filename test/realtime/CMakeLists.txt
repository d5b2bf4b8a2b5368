# Real-time runs of the emulator (partitions on SCHED_FIFO threads at their rates): the
# scheduler, what real time judges (the host deadline, not the board's stage budgets: docs/
# timing.md), interrupted runs. Each test runs alone (RUN_SERIAL): a parallel test's load would
# change what is measured. Labelled `threads` (also run under host-tsan).
visforce_unit_test(realtime_emu
  SOURCES test_realtime.cpp test_interrupt.cpp test_host_stall.cpp
  DEPENDS visforce_emu_runner
  RUN_SERIAL
  TIMEOUT 300)
target_include_directories(realtime_emu PRIVATE ${PROJECT_SOURCE_DIR}/test/unit/emu_runner ${PROJECT_SOURCE_DIR}/test/fault)
target_compile_definitions(realtime_emu PRIVATE VISFORCE_EMU_BINARY="$<TARGET_FILE:visforce-emu>")
add_dependencies(realtime_emu visforce-emu)
