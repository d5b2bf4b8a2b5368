#include "run_loop.hpp"

#include "registers.hpp"

namespace visforce::board::run_loop {
namespace {

std::uint32_t g_ticks_per_us = 1;
std::uint32_t g_reload = 0;
std::atomic<std::uint32_t> g_ms{0};
RateTask* g_control = nullptr;
RateTask* g_background = nullptr;
std::atomic<bool> g_control_busy{false};
std::atomic<bool> g_background_released{false};
std::atomic<bool> g_background_busy{false};

static_assert(std::atomic<std::uint32_t>::is_always_lock_free, "need lock-free 32-bit atomics");
static_assert(std::atomic<bool>::is_always_lock_free, "need lock-free atomic<bool>");

void record(RateTask& task, std::int64_t t0, std::int64_t t1) {
  const auto dt = static_cast<std::uint32_t>(t1 - t0);
  TaskStats& s = task.stats;
  ++s.runs;
  s.last_us = dt;
  s.total_us += dt;
  if (dt > s.max_us) s.max_us = dt;
  if (dt > task.budget_us) ++s.overruns;
}

}  // namespace

void start(std::uint32_t cpu_hz, RateTask* control, RateTask* background) {
  using namespace cm7;
  g_control = control;
  g_background = background;
  g_ticks_per_us = cpu_hz / 1'000'000u;
  g_reload = cpu_hz / 1000u - 1u;
  // PendSV (control) below SysTick (time base); both above thread mode (vision).
  reg(kScbShpr3) = (reg(kScbShpr3) & 0x0000FFFFu) | (0x40u << 24) | (0x80u << 16);
  reg(kSysTickLoad) = g_reload;
  reg(kSysTickVal) = 0;
  reg(kSysTickCtrl) = kSysTickEnable | kSysTickTickInt | kSysTickClkSourceCpu;
}

void stop() { cm7::reg(cm7::kSysTickCtrl) = 0; }

namespace {

/// The millisecond count and the SysTick value of one instant.
void read_time(std::uint32_t& ms, std::uint32_t& val) {
  // Callers run below SysTick's priority (PendSV, thread mode), so a tick between the two reads
  // of the millisecond count means the SysTick handler ran: read again.
  do {
    ms = g_ms.load(std::memory_order_acquire);
    val = cm7::reg(cm7::kSysTickVal);
  } while (ms != g_ms.load(std::memory_order_acquire));
}

}  // namespace

std::int64_t now_us() {
  std::uint32_t ms = 0;
  std::uint32_t val = 0;
  read_time(ms, val);
  return static_cast<std::int64_t>(ms) * 1000 + (g_reload - val) / g_ticks_per_us;
}

std::uint64_t now_ticks() {
  std::uint32_t ms = 0;
  std::uint32_t val = 0;
  read_time(ms, val);
  return static_cast<std::uint64_t>(ms) * (g_reload + 1u) + (g_reload - val);
}

void run_background(std::uint32_t control_runs) {
  for (;;) {
    if (control_runs != 0u && g_control != nullptr && g_control->stats.runs >= control_runs) return;
    if (g_background != nullptr && g_background_released.exchange(false)) {
      g_background_busy.store(true);
      const std::int64_t t0 = now_us();
      g_background->step(t0);
      record(*g_background, t0, now_us());
      g_background_busy.store(false);
      continue;
    }
    cm7::wfi();
  }
}

}  // namespace visforce::board::run_loop

using namespace visforce::board;

extern "C" void SysTick_Handler();
extern "C" void PendSV_Handler();

extern "C" void SysTick_Handler() {
  const std::uint32_t ms = run_loop::g_ms.fetch_add(1u, std::memory_order_acq_rel) + 1u;
  if (run_loop::g_control != nullptr && ms % run_loop::g_control->period_ms == run_loop::g_control->phase_ms) {
    if (run_loop::g_control_busy.load()) {
      ++run_loop::g_control->stats.slips;
    } else {
      visforce::board::cm7::reg(visforce::board::cm7::kScbIcsr) = visforce::board::cm7::kIcsrPendSvSet;
    }
  }
  if (run_loop::g_background != nullptr && ms % run_loop::g_background->period_ms == run_loop::g_background->phase_ms) {
    if (run_loop::g_background_busy.load() || run_loop::g_background_released.load()) {
      ++run_loop::g_background->stats.slips;
    }
    run_loop::g_background_released.store(true);
  }
}

extern "C" void PendSV_Handler() {
  run_loop::g_control_busy.store(true);
  const std::int64_t t0 = run_loop::now_us();
  run_loop::g_control->step(t0);
  run_loop::record(*run_loop::g_control, t0, run_loop::now_us());
  run_loop::g_control_busy.store(false);
}
