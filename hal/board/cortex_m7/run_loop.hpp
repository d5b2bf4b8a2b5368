#pragma once
// The board's scheduler, in the manner of ArduPilot's task table and F Prime's rate groups:
// SysTick (1 kHz) is the time base; the control partition runs in the PendSV handler at its
// rate (it preempts vision, as the T801 ran independently of the C40 in the original system);
// the vision partition runs in thread mode. Each task counts runs, overruns of its time budget
// and slips (a release that arrives while the previous activation still runs).

#include <atomic>
#include <cstdint>

namespace visforce::board {

struct TaskStats {
  std::uint32_t runs = 0;
  std::uint32_t overruns = 0;  ///< activations longer than budget_us
  std::uint32_t slips = 0;     ///< releases that found the previous activation unfinished
  std::uint32_t max_us = 0;
  std::uint32_t last_us = 0;
  std::uint64_t total_us = 0;
};

struct RateTask {
  const char* name;
  void (*step)(std::int64_t now_us);
  std::uint32_t period_ms;
  std::uint32_t budget_us;
  TaskStats stats;
  /// Released at the ticks where ms % period_ms == phase_ms (0: on the period). The PIL image
  /// (test/target/pil_firmware.cpp) shifts vision by it to replay the emulator's order.
  std::uint32_t phase_ms = 0;
};

namespace run_loop {

/// Starts SysTick at 1 kHz from a `cpu_hz` core clock. `control` runs in PendSV, `background`
/// in thread mode from run_background().
void start(std::uint32_t cpu_hz, RateTask* control, RateTask* background);

/// Monotonic time since start(), in microseconds.
std::int64_t now_us();

/// Monotonic time since start() in core clock cycles (SysTick resolution). Under QEMU's
/// -icount shift=S a cycle is cpu_hz⁻¹ of virtual time, i.e. 10⁹ / (2^S · cpu_hz) instructions.
std::uint64_t now_ticks();

/// Runs the background task whenever it is released, sleeping otherwise, until the control
/// task has run `control_runs` times (0: forever).
void run_background(std::uint32_t control_runs);

/// Stops SysTick (before exit in tests).
void stop();

}  // namespace run_loop
}  // namespace visforce::board
