// Wall time of the partition steps on RECORDED inputs (docs/timing.md, "Recorded inputs"): the
// control and the vision step of a recording of an emulator run (visforce-emu run ...
// --record-io DIR), replayed in the emulator's order through the real partitions; each
// benchmark iteration is one step of the recording (from --from-s on, 7.5 s by default: the
// contour following of sine_feedforward, whose main subtask starts at 7.45 s), timed alone (manual time), cycling through the
// recording as often as the benchmark needs. The *Cpu variants time the step by the thread's CPU
// clock instead of the wall clock.
//
//   bench_replay --recording=DIR [--from-s=7.5] --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
//
// Without --recording the folder comes from VISFORCE_PIL_RECORDING. No recording: the
// benchmarks report an error and the program exits 1.
#include <benchmark/benchmark.h>

#include <time.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>

#include "recorded_replay.hpp"

namespace {

using visforce::timing::RecordedReplay;
using visforce::timing::Recording;

std::string g_dir;
double g_from_s = 7.5;
std::unique_ptr<Recording> g_recording;
bool g_failed = false;

std::uint64_t now_ns() {
  return static_cast<std::uint64_t>(
      std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch()).count());
}

// The step's thread CPU time: on a shared machine it leaves out the time other processes held
// the core (a clock_gettime call more per step, about 0.1-0.3 µs).
std::uint64_t cpu_ns() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<std::uint64_t>(ts.tv_sec) * 1'000'000'000u + static_cast<std::uint64_t>(ts.tv_nsec);
}

void bench_step(benchmark::State& state, bool vision, std::uint64_t (*clock)()) {
  if (!g_recording) {
    g_failed = true;
    state.SkipWithError("no recording: pass --recording=DIR or set VISFORCE_PIL_RECORDING");
    return;
  }
  const auto from_us = static_cast<std::int64_t>(g_from_s * 1e6);
  auto replay = std::make_unique<RecordedReplay>(*g_recording);
  auto clocks = [&](RecordedReplay& r) { r.rig().set_step_clocks(vision ? nullptr : clock, vision ? clock : nullptr); };
  clocks(*replay);
  std::uint64_t steps = 0;
  for (auto _ : state) {
    for (;;) {
      std::int64_t t = 0;
      const RecordedReplay::Next next = replay->peek(t);
      if (next == RecordedReplay::Next::end) {
        replay = std::make_unique<RecordedReplay>(*g_recording);  // again from the start
        clocks(*replay);
        continue;
      }
      const bool mine = (next == RecordedReplay::Next::vision) == vision;
      const auto& cost = vision ? replay->rig().vision_cost() : replay->rig().control_cost();
      const std::uint64_t before = cost.total;
      replay->run(next);
      if (mine && t >= from_us) {
        state.SetIterationTime(static_cast<double>(cost.total - before) * 1e-9);
        ++steps;
        break;
      }
    }
  }
  state.counters["steps"] = static_cast<double>(steps);
}

void BM_ControlStepRecorded(benchmark::State& state) { bench_step(state, false, now_ns); }
void BM_VisionStepRecorded(benchmark::State& state) { bench_step(state, true, now_ns); }
void BM_ControlStepRecordedCpu(benchmark::State& state) { bench_step(state, false, cpu_ns); }
void BM_VisionStepRecordedCpu(benchmark::State& state) { bench_step(state, true, cpu_ns); }
BENCHMARK(BM_ControlStepRecorded)->UseManualTime()->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_VisionStepRecorded)->UseManualTime()->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ControlStepRecordedCpu)->UseManualTime()->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_VisionStepRecordedCpu)->UseManualTime()->Unit(benchmark::kMicrosecond);

}  // namespace

int main(int argc, char** argv) {
  if (const char* env = std::getenv("VISFORCE_PIL_RECORDING")) g_dir = env;
  int kept = 1;
  for (int i = 1; i < argc; ++i) {
    if (std::strncmp(argv[i], "--recording=", 12) == 0) {
      g_dir = argv[i] + 12;
    } else if (std::strncmp(argv[i], "--from-s=", 9) == 0) {
      g_from_s = std::strtod(argv[i] + 9, nullptr);
    } else {
      argv[kept++] = argv[i];
    }
  }
  argc = kept;
  if (!g_dir.empty()) {
    try {
      g_recording = std::make_unique<Recording>(g_dir);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "bench_replay: %s\n", e.what());
    }
  }
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return g_failed ? 1 : 0;
}
