// Timing of the task frame formalism code on the host: parsing a book program, one control
// cycle of the hybrid controller and of the sequencer, and the loop analysis of §3.3.
#include <benchmark/benchmark.h>

#include <cstring>
#include <memory>

#include "tff/hybrid_controller.hpp"
#include "tff/loop_analysis.hpp"
#include "tff/sequencer.hpp"
#include "tff/task_parser.hpp"

namespace {

using namespace visforce::tff;

constexpr const char* kPlanarContourFollowing = R"(TASK EXAMPLE: Planar contour following {
with task frame: variable - visual servoing
  x: velocity 25 mm/sec
  y: force 30 N
  z: velocity 0 mm/sec
  θx: velocity 0 rad/sec
  θy: velocity 0 rad/sec
  θz: track on velocities with feedforward
until relative distance > 550 mm}
)";

constexpr const char* kSubtask13 = R"(SUBTASK 1.3: {
task frame: fixed
x: velocity 0 mm/sec
y: feature distance in camera frame 0 mm
z: velocity 0 mm/sec
θx: velocity 0 rad/sec
θy: velocity 0 rad/sec
θz: feature angle in camera frame 0 rad
until θz feature angle >-0.1 rad and <0.1 rad
and y feature distance <0.5 mm and >-0.5 mm }
)";

void BM_ParseSubtask13(benchmark::State& state) {
  auto program = std::make_unique<Program>();
  ParseError err;
  const std::size_t n = std::strlen(kSubtask13);
  for (auto _ : state) {
    benchmark::DoNotOptimize(parse_program(kSubtask13, n, *program, err));
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * n));
}
BENCHMARK(BM_ParseSubtask13);

void BM_ControllerPlanarContourFollowing(benchmark::State& state) {
  auto program = std::make_unique<Program>();
  ParseError err;
  parse_program(kPlanarContourFollowing, std::strlen(kPlanarContourFollowing), *program, err);
  TaskInputs in;
  in.W_tf << 1, 31, 0, 0, 0, 0;
  in.V_tf_cmd_prev << 25, 0.4, 0, 0, 0, 0;
  in.feedforward[5] = 0.2;
  in.feedforward_valid[5] = true;
  for (auto _ : state) {
    benchmark::DoNotOptimize(compute_command(program->subtasks[0], in));
  }
}
BENCHMARK(BM_ControllerPlanarContourFollowing);

void BM_SequencerStepSubtask13(benchmark::State& state) {
  auto program = std::make_unique<Program>();
  ParseError err;
  parse_program(kSubtask13, std::strlen(kSubtask13), *program, err);
  TaskInputs in;
  in.feature[5] = {0.3, true, 0};
  in.feature[1] = {0.3, true, 0};
  Sequencer seq;
  seq.start(*program, in, 0);
  visforce::TimeUs t = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(seq.step(*program, in, t += 10'000));
  }
}
BENCHMARK(BM_SequencerStepSubtask13);

void BM_ForceLoopAnalysis(benchmark::State& state) {
  for (auto _ : state) {
    benchmark::DoNotOptimize(analyse_force_loop({4.0, 100.0, 2.5, 1}));
  }
}
BENCHMARK(BM_ForceLoopAnalysis)->Unit(benchmark::kMillisecond);

void BM_ForceLoopMarginalGain(benchmark::State& state) {
  const auto model = force_loop_model({1.0, 100.0, 2.5, 1});
  for (auto _ : state) {
    benchmark::DoNotOptimize(marginal_gain(model.value()));
  }
}
BENCHMARK(BM_ForceLoopMarginalGain)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
