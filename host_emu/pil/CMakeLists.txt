# Processor in the loop, host side (docs/timing.md): the recorder of the partitions' I/O that
# visforce-emu runs with --record-io, and visforce-replay, the host replay of a recording.
visforce_host_library(visforce_emu_pil
  SOURCES io_recorder.cpp
  INCLUDES ${PROJECT_SOURCE_DIR}/host_emu
  DEPENDS visforce_hal_replay visforce_partitions visforce_skills)

visforce_host_executable(visforce-replay
  SOURCES replay_main.cpp
  DEPENDS visforce_hal_replay visforce_skills)
