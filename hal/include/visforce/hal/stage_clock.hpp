#pragma once
// StageClock: the time stamps the partitions' stage monitors (firmware/rt/stage_monitor.hpp)
// measure their stages with. The partitions call it at the start of a cycle and at the end of
// every stage; it answers with the time (µs) at that point.
//
//   ClockStageClock   stamps from a Clock: the board (its monotonic time base; a cycle counter
//                     such as the DWT's gives sub-µs resolution) and the emulator in real time;
//   the emulator's lockstep clock (host_emu/runner/emu_hal.hpp) charges each stage a simulated
//   execution time from the stage and the work it reports, plus injected time from the
//   scenario, so that the monitor sees deterministic durations.
//
// A Hal without a StageClock (Hal::stage_clock == nullptr) measures with Hal::clock.

#include <cstdint>

#include "core/types.hpp"
#include "visforce/hal/clock.hpp"

namespace visforce::hal {

/// The partition a stamp is for (a lockstep clock keeps one running total per partition).
enum class PartitionId : std::uint8_t { control = 0, vision = 1 };

class StageClock {
 public:
  /// A cycle of `partition` starts at `now_us` (the partition's step time). Returns the stamp
  /// its first stage is measured from.
  virtual TimeUs cycle_start(PartitionId partition, TimeUs now_us) = 0;
  /// Stage `stage` (rt::ControlStage / rt::VisionStage as an index) of `partition` has ended
  /// after doing `work` (a stage-specific amount: scan lines, pixels, 1 for "ran its full
  /// path", 0 for "nothing to do"; a simulated clock charges for it, a real one ignores it).
  /// Returns the stamp.
  virtual TimeUs stage_end(PartitionId partition, std::uint8_t stage, std::uint32_t work) = 0;

 protected:
  ~StageClock() = default;
};

/// Stamps from a Clock, whatever the stage.
class ClockStageClock final : public StageClock {
 public:
  explicit ClockStageClock(const Clock& clock) : clock_(clock) {}
  TimeUs cycle_start(PartitionId, TimeUs) override { return clock_.now_us(); }
  TimeUs stage_end(PartitionId, std::uint8_t, std::uint32_t) override { return clock_.now_us(); }

 private:
  const Clock& clock_;
};

}  // namespace visforce::hal
