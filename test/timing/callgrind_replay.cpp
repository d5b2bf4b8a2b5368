// Fixed-count driver for the instruction budgets of the partition steps on RECORDED inputs
// (docs/timing.md, "Recorded inputs"): replays a recording of an emulator run in the emulator's
// order and lets callgrind collect only inside n steps of one partition, those starting at or
// after --from-s seconds of the run (the steps before, and all steps of the other partition,
// run uncounted).
//
//   callgrind_replay RECORDING_DIR control|vision N [--from-s S]
//   valgrind --tool=callgrind callgrind_replay ... (tools/scripts/callgrind_budget.py runs N+1 and 1)
//
// Collection is switched off first thing in main() and on and off around each counted step
// (CALLGRIND_TOGGLE_COLLECT), so the two runs of the budget check differ by exactly N steps.
#include <valgrind/callgrind.h>

#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>

#include "recorded_replay.hpp"

namespace {

bool g_counting = false;

std::uint64_t toggle() {
  if (g_counting) CALLGRIND_TOGGLE_COLLECT;
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CALLGRIND_TOGGLE_COLLECT;  // off: the start-up and the loading are not counted
  if (argc < 4) {
    std::fprintf(stderr, "usage: callgrind_replay RECORDING_DIR control|vision N [--from-s S]\n");
    return 2;
  }
  const std::string dir = argv[1];
  const std::string which = argv[2];
  const long n = std::strtol(argv[3], nullptr, 10);
  double from_s = 0.0;
  for (int i = 4; i + 1 < argc; ++i) {
    if (std::string(argv[i]) == "--from-s") from_s = std::strtod(argv[++i], nullptr);
  }
  if ((which != "control" && which != "vision") || n < 1) {
    std::fprintf(stderr, "callgrind_replay: give control or vision and N >= 1\n");
    return 2;
  }
  try {
    using visforce::timing::RecordedReplay;
    const visforce::timing::Recording recording(dir);
    RecordedReplay replay(recording);
    const bool vision = which == "vision";
    replay.rig().set_step_clocks(vision ? nullptr : toggle, vision ? toggle : nullptr);
    const auto from_us = static_cast<std::int64_t>(from_s * 1e6);
    long counted = 0;
    while (counted < n) {
      std::int64_t t = 0;
      const RecordedReplay::Next next = replay.peek(t);
      if (next == RecordedReplay::Next::end) {
        std::fprintf(stderr, "callgrind_replay: the recording has only %ld %s steps after %.2f s\n", counted,
                     which.c_str(), from_s);
        return 1;
      }
      const bool mine = (next == RecordedReplay::Next::vision) == vision;
      g_counting = mine && t >= from_us;
      replay.run(next);
      if (g_counting) ++counted;
      g_counting = false;
    }
    std::printf("callgrind_replay: %ld %s steps from %.2f s\n", counted, which.c_str(), from_s);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "callgrind_replay: %s\n", e.what());
    return 1;
  }
  return 0;
}
