# Recorded I/O and replay (docs/timing.md, "Processor in the loop"): the format of an emulator
# run's HAL calls, a HAL bundle that answers from them, and the rig that replays both
# partitions. Firmware side: built under the core's rules, also for the board.
visforce_hal_module(visforce_hal_replay
  SOURCES
    io_format.cpp
    out_fields.cpp
    replay_hal.cpp
    replay_rig.cpp
  DEPENDS visforce_partitions visforce_skills visforce_hal_interfaces visforce_core)
