#pragma once
// Periodic activation: releases a task every period on absolute times (no drift), and tells the
// task how late it woke and how many releases it missed. The POSIX backend (PeriodicTimer,
// PeriodicThread in hal/posix) sleeps with clock_nanosleep(TIMER_ABSTIME); on the board the
// SysTick/PendSV run loop plays this role (hal/board/cortex_m7/run_loop.*).

#include <cstdint>

#include "core/types.hpp"

namespace visforce::hal {

struct Activation {
  std::uint64_t index = 0;   ///< release number (0 for the first), counting missed ones
  TimeUs release_us = 0;     ///< the scheduled release time (start + index * period)
  TimeUs woke_us = 0;        ///< when the task actually started
  std::uint32_t missed = 0;  ///< releases skipped since the previous activation (overrun)
};

struct ActivationStats {
  std::uint64_t activations = 0;
  std::uint64_t missed_releases = 0;  ///< releases skipped because a step ran past them
  TimeUs max_latency_us = 0;          ///< worst woke_us - release_us
};

class PeriodicActivation {
 public:
  /// Blocks until the next release and returns it. If the caller overran one or more periods,
  /// the missed releases are skipped (counted in `missed`), never run back to back.
  virtual Activation wait_next() = 0;
  virtual TimeUs period_us() const = 0;
  virtual ActivationStats stats() const = 0;

 protected:
  ~PeriodicActivation() = default;
};

}  // namespace visforce::hal
