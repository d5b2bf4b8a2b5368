#pragma once
// The time base of a real-time emulation: CLOCK_MONOTONIC since the run's start, minus the time
// the emulation was paused because the host did not run it at all (a host stall: the hypervisor
// or the kernel kept the emulation's CPU from it for longer than a limit, docs/timing.md).
// Emulated time never runs backwards; a pause only holds it still for the stall's length.
//
// One thread pauses (the world's); any thread reads now_us() and monotonic_of(). The stall
// record (count, total, worst, when) is read once the threads have stopped.

#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>

#include "core/types.hpp"

namespace visforce::hal::posix {

struct HostStallRecord {
  std::uint64_t count = 0;
  TimeUs total_us = 0;
  TimeUs max_us = 0;
  static constexpr std::size_t kKept = 16;
  std::array<TimeUs, kKept> at_us{};        ///< emulated time of the first kKept stalls
  std::array<TimeUs, kKept> length_us{};    ///< and their lengths
};

class PausableTimeBase {
 public:
  explicit PausableTimeBase(TimeUs start_monotonic_us) : start_(start_monotonic_us) {}

  /// Emulated time, µs since the start.
  TimeUs now_us() const;
  /// The CLOCK_MONOTONIC time at which emulated time reaches `t_us` (if no pause comes first).
  TimeUs monotonic_of(TimeUs t_us) const { return start_ + paused_.load(std::memory_order_acquire) + t_us; }
  TimeUs start_monotonic_us() const { return start_; }
  TimeUs paused_us() const { return paused_.load(std::memory_order_acquire); }

  /// Holds emulated time still for `stall_us` that the host withheld, the stall having begun at
  /// emulated time `at_us`. Called by one thread only.
  void pause(TimeUs at_us, TimeUs stall_us);
  const HostStallRecord& stalls() const { return stalls_; }

 private:
  TimeUs start_;
  std::atomic<TimeUs> paused_{0};
  HostStallRecord stalls_{};
};

}  // namespace visforce::hal::posix
