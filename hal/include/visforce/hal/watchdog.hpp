#pragma once
// Watchdog: the control partition proves it is alive by kicking it every cycle; when the kicks
// stop for longer than the timeout the watchdog expires and the drive layer (hal/kuka361) stops
// the robot. The board backs it with the independent watchdog (IWDG), which also resets the MCU.

#include "core/types.hpp"

namespace visforce::hal {

class Watchdog {
 public:
  virtual void kick(TimeUs now_us) = 0;
  /// True once `now_us` is past the last kick plus the timeout (or nothing was ever kicked).
  virtual bool expired(TimeUs now_us) const = 0;
  virtual TimeUs timeout_us() const = 0;

 protected:
  ~Watchdog() = default;
};

/// A watchdog in software: expiry is judged from the time stamps handed in.
class DeadlineWatchdog final : public Watchdog {
 public:
  explicit DeadlineWatchdog(TimeUs timeout_us) : timeout_(timeout_us) {}
  void kick(TimeUs now_us) override {
    last_kick_ = now_us;
    kicked_ = true;
  }
  bool expired(TimeUs now_us) const override { return !kicked_ || now_us - last_kick_ > timeout_; }
  TimeUs timeout_us() const override { return timeout_; }

 private:
  TimeUs timeout_;
  TimeUs last_kick_ = 0;
  bool kicked_ = false;
};

}  // namespace visforce::hal
