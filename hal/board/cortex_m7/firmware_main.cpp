// Entry point of visforce-firmware on every Cortex-M7 board: banner, the two partitions on the
// run loop (control in PendSV at 100 Hz, vision in thread mode at 25 Hz), and a statistics
// report when a finite number of cycles was requested.

#include <cstdint>

#include "board.hpp"
#include "partitions/control_partition.hpp"
#include "partitions/vision_partition.hpp"
#include "run_loop.hpp"
#include "text.hpp"

#ifndef VISFORCE_VERSION_STRING
#define VISFORCE_VERSION_STRING "unknown"
#endif

namespace {

visforce::partitions::ControlPartition g_control;
visforce::partitions::VisionPartition g_vision;

void control_step(std::int64_t now_us) { g_control.step(now_us); }
void vision_step(std::int64_t now_us) { g_vision.step(now_us); }

// Periods in ms of the 1 kHz time base; budgets in µs (see docs/porting.md).
visforce::board::RateTask g_control_task{"control", control_step, 10, 2000, {}};
visforce::board::RateTask g_vision_task{"vision", vision_step, 40, 20000, {}};

void report(const visforce::board::RateTask& task) {
  visforce::board::Text<160> line;
  const visforce::board::TaskStats& s = task.stats;
  const std::uint32_t mean = s.runs ? static_cast<std::uint32_t>(s.total_us / s.runs) : 0u;
  line << task.name << ": runs=" << s.runs << " slips=" << s.slips << " overruns=" << s.overruns
       << " max_us=" << s.max_us << " mean_us=" << mean << "\n";
  visforce::board::console_write(line.c_str());
}

}  // namespace

int main() {
  using namespace visforce::board;
  init();
  {
    Text<160> banner;
    banner << "visforce firmware " << VISFORCE_VERSION_STRING << " on " << name() << "\n";
    console_write(banner.c_str());
  }
  const std::uint32_t cycles = requested_control_cycles();
  run_loop::start(cpu_hz(), &g_control_task, &g_vision_task);
  run_loop::run_background(cycles);
  run_loop::stop();

  report(g_control_task);
  report(g_vision_task);
  const bool ok = g_control_task.stats.runs >= cycles && g_control.steps() == g_control_task.stats.runs;
  {
    Text<80> end;
    end << "visforce firmware: " << (ok ? "clean exit" : "FAILED") << " after " << g_control.steps()
        << " control cycles\n";
    console_write(end.c_str());
  }
  finish(ok);
}
