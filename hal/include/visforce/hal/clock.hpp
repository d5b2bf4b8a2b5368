#pragma once
// Clock: monotonic microseconds. The only source of time the firmware sees; algorithms get time
// as an argument taken from here once per step. Implemented by the POSIX clock (CLOCK_MONOTONIC),
// the emulator's simulated clock, ManualClock (tests) and the board's SysTick time base.

#include "core/types.hpp"

namespace visforce::hal {

class Clock {
 public:
  /// Microseconds since an arbitrary epoch; never decreases.
  virtual TimeUs now_us() const = 0;

 protected:
  ~Clock() = default;
};

/// A clock that moves only when told to: tests and lockstep simulation.
class ManualClock final : public Clock {
 public:
  explicit ManualClock(TimeUs start_us = 0) : now_(start_us) {}
  TimeUs now_us() const override { return now_; }
  /// Moves to `t_us`; a time in the past is ignored (the clock is monotonic).
  void set(TimeUs t_us) {
    if (t_us > now_) now_ = t_us;
  }
  void advance(TimeUs dt_us) {
    if (dt_us > 0) now_ += dt_us;
  }

 private:
  TimeUs now_;
};

}  // namespace visforce::hal
