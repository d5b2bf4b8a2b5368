#pragma once
// Vision partition (25 Hz; 30 Hz and 12.5 Hz configurable): image processing, camera control
// signals, path logging and matching, feedforward. Talks to the control partition only
// through rt/ mailboxes. At this stage it only counts its activations.

#include <cstdint>

#include "core/types.hpp"

namespace visforce::partitions {

class VisionPartition {
 public:
  static constexpr double kDefaultRateHz = 25.0;

  /// One vision cycle at time `now_us` (monotonic µs).
  void step(TimeUs now_us);

  std::uint32_t steps() const { return steps_; }
  TimeUs last_step_us() const { return last_step_us_; }

 private:
  std::uint32_t steps_ = 0;
  TimeUs last_step_us_ = 0;
};

}  // namespace visforce::partitions
