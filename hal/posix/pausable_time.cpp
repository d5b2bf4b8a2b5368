#include "hal/posix/pausable_time.hpp"

#include <algorithm>

#include "hal/posix/posix_clock.hpp"

namespace visforce::hal::posix {

TimeUs PausableTimeBase::now_us() const {
  return monotonic_now_us() - start_ - paused_.load(std::memory_order_acquire);
}

void PausableTimeBase::pause(TimeUs at_us, TimeUs stall_us) {
  if (stall_us <= 0) return;
  if (stalls_.count < HostStallRecord::kKept) {
    stalls_.at_us[stalls_.count] = at_us;
    stalls_.length_us[stalls_.count] = stall_us;
  }
  ++stalls_.count;
  stalls_.total_us += stall_us;
  stalls_.max_us = std::max(stalls_.max_us, stall_us);
  paused_.fetch_add(stall_us, std::memory_order_acq_rel);
}

}  // namespace visforce::hal::posix
