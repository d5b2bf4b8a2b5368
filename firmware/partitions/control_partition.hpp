#pragma once
// Control partition (100 Hz): robot control and force acquisition. A plain step function over
// explicit inputs so that the board's run loop, the emulator and the tests drive it the same way.
// At this stage it only counts its activations; the emulator issue gives it its inputs.

#include <cstdint>

#include "core/types.hpp"

namespace visforce::partitions {

class ControlPartition {
 public:
  static constexpr double kRateHz = 100.0;

  /// One control cycle at time `now_us` (monotonic µs).
  void step(TimeUs now_us);

  std::uint32_t steps() const { return steps_; }
  TimeUs last_step_us() const { return last_step_us_; }

 private:
  std::uint32_t steps_ = 0;
  TimeUs last_step_us_ = 0;
};

}  // namespace visforce::partitions
