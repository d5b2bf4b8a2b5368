#pragma once
// The POSIX clock: CLOCK_MONOTONIC in microseconds, the same time base in every process of the
// machine (the Unix-socket bus stamps frames with it).

#include "visforce/hal/clock.hpp"

namespace visforce::hal::posix {

/// CLOCK_MONOTONIC, µs.
TimeUs monotonic_now_us();
/// CLOCK_REALTIME, µs since the Unix epoch (candump log time stamps).
TimeUs realtime_now_us();

class PosixClock final : public Clock {
 public:
  TimeUs now_us() const override { return monotonic_now_us(); }
};

}  // namespace visforce::hal::posix
