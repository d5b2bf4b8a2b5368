#pragma once
// Periodic activation on POSIX: releases on absolute CLOCK_MONOTONIC times with
// clock_nanosleep(TIMER_ABSTIME), so periods never drift; an overrun skips the releases it missed
// (counted) instead of running them back to back. PeriodicThread runs a step in its own thread,
// SCHED_FIFO when the system permits, plain SCHED_OTHER otherwise, and says which and why;
// optionally pinned to one CPU.
//
// On a PausableTimeBase the releases are in emulated time: a timer told to pause beyond a limit
// turns a wake-up later than that limit into a pause of the base (a host stall, not an overrun),
// and every timer on the base sleeps again when a pause moved its release.

#include <atomic>
#include <functional>
#include <string>
#include <thread>

#include "hal/posix/pausable_time.hpp"
#include "visforce/hal/periodic.hpp"

namespace visforce::hal::posix {

class PeriodicTimer final : public PeriodicActivation {
 public:
  /// The first release is at `first_release_us` (default: now).
  explicit PeriodicTimer(TimeUs period_us, TimeUs first_release_us = -1);
  /// Releases in `base`'s time, the first at its now. With `pause_beyond_us` > 0, a wake-up later
  /// than that after its release pauses `base` by the lateness (one timer per base may).
  PeriodicTimer(TimeUs period_us, PausableTimeBase& base, TimeUs pause_beyond_us = 0);
  Activation wait_next() override;
  TimeUs period_us() const override { return period_; }
  ActivationStats stats() const override { return stats_; }

 private:
  TimeUs now() const;
  void sleep_until_release(TimeUs release) const;

  TimeUs period_;
  PausableTimeBase* base_ = nullptr;  ///< null: releases on CLOCK_MONOTONIC itself
  TimeUs pause_beyond_us_ = 0;
  TimeUs start_;
  std::uint64_t next_index_ = 0;
  ActivationStats stats_{};
};

class PeriodicThread {
 public:
  struct Options {
    std::string name = "periodic";
    TimeUs period_us = 10'000;
    int fifo_priority = 50;  ///< 1..99; 0 asks for plain scheduling
    bool quiet = false;      ///< do not print the scheduling note to stderr
    int cpu = -1;            ///< pin to this CPU (must be allowed); -1: wherever the kernel puts it
    PausableTimeBase* time_base = nullptr;  ///< releases in this base's time (null: CLOCK_MONOTONIC)
    TimeUs pause_beyond_us = 0;             ///< see PeriodicTimer; needs time_base
  };
  using Step = std::function<void(const Activation&)>;

  PeriodicThread(Options options, Step step);
  ~PeriodicThread();  ///< stops and joins
  PeriodicThread(const PeriodicThread&) = delete;
  PeriodicThread& operator=(const PeriodicThread&) = delete;

  void stop();
  bool realtime() const { return realtime_; }
  /// "SCHED_FIFO priority 50[, CPU n]" or the reason it runs plain.
  const std::string& scheduling_note() const { return note_; }
  std::uint64_t activations() const { return activations_.load(); }
  std::uint64_t missed_releases() const { return missed_.load(); }
  TimeUs max_latency_us() const { return max_latency_.load(); }

 private:
  static void* entry(void* self);
  void run();

  Options options_;
  Step step_;
  std::atomic<bool> stop_{false};
  std::atomic<std::uint64_t> activations_{0};
  std::atomic<std::uint64_t> missed_{0};
  std::atomic<TimeUs> max_latency_{0};
  bool realtime_ = false;
  std::string note_;
  unsigned long thread_ = 0;  // pthread_t
  bool joinable_ = false;
};

}  // namespace visforce::hal::posix
