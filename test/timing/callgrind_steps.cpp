// Fixed-count driver for instruction counts of the partition steps under callgrind
// (tools/scripts/callgrind_budget.py runs it with N+1 and 1 iterations and takes the difference):
//   callgrind_steps KERNEL N [TASK_FILE]
// KERNEL is one of step_kernels.hpp (the same kernels the Cortex-M7 counts under QEMU), or a
// host-only one:
//   schunk_cycle       SchunkDriver::cycle with the reply to the previous request waiting:
//                      poll, decode two frames, wrench (gain · gauges), next request
//   hybrid_controller  compute_command for the first subtask of TASK_FILE (Table 3.1)
#include <array>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <string>

#include "../unit/hal_schunk/schunk_fuzz_harness.hpp"
#include "schunk/driver.hpp"
#include "step_kernels.hpp"
#include "tff/hybrid_controller.hpp"
#include "tff/task_parser.hpp"

namespace {

using namespace visforce;
namespace sk = hal::schunk;

/// Start-up through the scripted sensor of the fuzz harness; then, running, the two reply
/// frames of each gauge request come from a fixed queue, stamped 300 µs after the request, so
/// that the measured loop holds the driver's work and a frame copy, nothing else.
class GaugePort final : public hal::CanPort {
 public:
  test::ScriptPort startup;
  bool running = false;
  TimeUs now = 0;
  sk::GaugeReading reading{};

  hal::HalStatus send(const hal::CanFrame& f, TimeUs deadline) override {
    if (!running) return startup.send(f, deadline);
    if (f.can_id == sk::can_id(sk::kDefaultBaseId, sk::Opcode::read_gauges)) {
      const auto frames = sk::reply_gauges(sk::kDefaultBaseId, reading);
      for (const hal::CanFrame& r : frames) {
        queue_[count_] = r;
        queue_[count_].timestamp_us = now + 300;
        ++count_;
      }
    }
    return hal::HalStatus::ok;
  }
  hal::HalStatus receive(hal::CanFrame& out) override {
    if (!running) return startup.receive(out);
    if (head_ == count_) {
      head_ = count_ = 0;
      return hal::HalStatus::empty;
    }
    out = queue_[head_++];
    return hal::HalStatus::ok;
  }
  hal::HalStatus set_filters(const hal::CanFilter* f, std::size_t n) override { return startup.set_filters(f, n); }
  hal::CanBusState state() const override { return hal::CanBusState::error_active; }
  hal::CanStats stats() const override { return {}; }

 private:
  std::array<hal::CanFrame, 4> queue_{};
  std::size_t head_ = 0;
  std::size_t count_ = 0;
};

int schunk_cycle(long n, double& acc) {
  GaugePort port;
  sk::SchunkDriver driver(port, sk::DriverConfig{});
  port.startup.auto_answer = true;
  driver.start(0);
  TimeUs t = 0;
  for (int i = 0; i < 40 && !driver.running(); ++i) {
    port.startup.now = t += 1000;
    driver.poll(t);
  }
  if (!driver.running()) {
    std::fprintf(stderr, "schunk_cycle: the scripted start-up did not finish\n");
    return 1;
  }
  port.running = true;
  port.now = t;
  driver.cycle(t);  // the first request
  for (long i = 0; i < n; ++i) {
    t += 10'000;
    port.now = t;
    for (std::size_t g = 0; g < 6; ++g) {
      port.reading.gauges[g] = static_cast<std::int16_t>(100 * static_cast<long>(g) + i % 50);
    }
    driver.cycle(t);
    acc += driver.latest(t).W_fs(2);
  }
  if (driver.stats().good_samples < static_cast<std::uint32_t>(n)) {
    std::fprintf(stderr, "schunk_cycle: %u good samples of %ld\n", driver.stats().good_samples, n);
    return 1;
  }
  return 0;
}

bool read_task(const char* path, tff::Program& program) {
  std::ifstream f(path, std::ios::binary);
  const std::string text((std::istreambuf_iterator<char>(f)), {});
  tff::ParseError err;
  if (!f || !tff::parse_program(text.data(), text.size(), program, err)) {
    std::fprintf(stderr, "hybrid_controller: cannot parse %s: %s\n", path, err.message);
    return false;
  }
  return true;
}

tff::Program g_program;

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: callgrind_steps KERNEL N [TASK_FILE]\n  kernels:");
    for (int k = 0; k < static_cast<int>(timing::StepKernel::count); ++k) {
      std::fprintf(stderr, " %s", timing::to_string(static_cast<timing::StepKernel>(k)));
    }
    std::fprintf(stderr, " schunk_cycle hybrid_controller (with TASK_FILE)\n");
    return 2;
  }
  const char* kernel = argv[1];
  const long n = std::atol(argv[2]);
  double acc = 0.0;

  if (const timing::StepKernel k = timing::kernel_named(kernel); k != timing::StepKernel::count) {
    acc = timing::run_kernel(k, n);
  } else if (std::strcmp(kernel, "schunk_cycle") == 0) {
    if (schunk_cycle(n, acc) != 0) return 1;
  } else if (std::strcmp(kernel, "hybrid_controller") == 0) {
    if (argc != 4 || !read_task(argv[3], g_program)) return 2;
    tff::TaskInputs in;
    in.W_tf << 1, 31, 0, 0, 0, 0;
    in.V_tf_cmd_prev << 25, 0.4, 0, 0, 0, 0;
    in.feedforward[5] = 0.2;
    in.feedforward_valid[5] = true;
    for (long i = 0; i < n; ++i, in.W_tf(1) += 1e-6) {
      const tff::ControllerOutput out = tff::compute_command(g_program.subtasks[0], in);
      acc += out.V_tf_cmd(1);
      in.V_tf_cmd_prev = out.V_tf_cmd;
    }
  } else {
    std::fprintf(stderr, "unknown kernel %s\n", kernel);
    return 2;
  }
  std::printf("%s x %ld: checksum %.6g\n", kernel, n, acc);
  return 0;
}
