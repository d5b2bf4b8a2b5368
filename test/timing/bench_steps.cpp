// Wall time per step of every kernel in step_kernels.hpp, measured the way the instruction
// budgets are: the time of N+1 iterations minus the time of 1, divided by N, so that each
// kernel's set-up (e.g. drawing its test image) cancels. Manual time, median of repetitions:
//   build/host/bin/bench_steps --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <chrono>
#include <string>

#include "step_kernels.hpp"

namespace {

using visforce::timing::StepKernel;

void run_step(benchmark::State& state, StepKernel k) {
  constexpr long kN = 100;
  double sink = 0.0;
  for (auto _ : state) {
    using Clock = std::chrono::steady_clock;
    const auto t0 = Clock::now();
    sink += visforce::timing::run_kernel(k, kN + 1);
    const auto t1 = Clock::now();
    sink += visforce::timing::run_kernel(k, 1);
    const auto t2 = Clock::now();
    const double many = std::chrono::duration<double>(t1 - t0).count();
    const double one = std::chrono::duration<double>(t2 - t1).count();
    state.SetIterationTime(many > one ? (many - one) / kN : 0.0);
  }
  benchmark::DoNotOptimize(sink);
}

}  // namespace

int main(int argc, char** argv) {
  for (int i = 0; i < static_cast<int>(StepKernel::count); ++i) {
    const auto k = static_cast<StepKernel>(i);
    benchmark::RegisterBenchmark((std::string("BM_Step/") + visforce::timing::to_string(k)).c_str(),
                                 [k](benchmark::State& s) { run_step(s, k); })
        ->UseManualTime()
        ->Iterations(50);  // each iteration runs the step 102 times and sets up twice
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
