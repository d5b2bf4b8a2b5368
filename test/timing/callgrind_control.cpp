// Fixed-count driver for instruction counts of the control partition's stages under callgrind
// (tools/scripts/callgrind_budget.py runs it with N+1 and 1 iterations and takes the difference):
//   callgrind_control KERNEL N [TASK_FILE]
// Kernels:
//   force_pipeline     ForcePipeline::step: bias, tool gravity, Butterworth, (A.15)
//   schunk_cycle       SchunkDriver::cycle with the reply to the previous request waiting:
//                      poll, decode two frames, wrench (gain · gauges), next request
//   hybrid_controller  compute_command for the first subtask of TASK_FILE (Table 3.1)
//   task_twist         task_twist_to_joint_velocities: J_ee, (A.9), damped solve, scaling
//   safety_check       SafetySupervisor::check on a nominal contour-following cycle
//   stage_monitor      one cycle of timing accounting: release, six stages, cycle, policy
#include <array>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <string>

#include "../unit/hal_schunk/schunk_fuzz_harness.hpp"
#include "core/butterworth.hpp"
#include "core/frames.hpp"
#include "force/force_pipeline.hpp"
#include "robot/joint_velocity.hpp"
#include "robot/kuka361.hpp"
#include "rt/stage_monitor.hpp"
#include "safety/supervisor.hpp"
#include "schunk/driver.hpp"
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
    std::fprintf(stderr,
                 "usage: callgrind_control force_pipeline|schunk_cycle|task_twist|safety_check|"
                 "stage_monitor N\n       callgrind_control hybrid_controller N TASK_FILE\n");
    return 2;
  }
  const char* kernel = argv[1];
  const long n = std::atol(argv[2]);
  double acc = 0.0;
  JointVec q;
  q << 0.3, 0.4, 1.0, -0.2, 0.6, 0.5;

  if (std::strcmp(kernel, "force_pipeline") == 0) {
    force::ForceCalibration cal;
    cal.tool = {1.2, Vec3(0, 0, 60)};
    force::ForcePipeline pipe(cal, *butterworth_lowpass2(100.0, 2.5));
    Wrench raw;
    raw << 1, 2, 20, 100, -50, 3;
    const Mat3 R = rot_x(3.0);
    const Pose T_fs_tf = planar_pose(0, 0, 0.5, 150);
    for (long i = 0; i < n; ++i, raw(2) += 1e-3) acc += pipe.step(raw, R, T_fs_tf)->W_tf(2);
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
  } else if (std::strcmp(kernel, "task_twist") == 0) {
    const robot::Kuka361 model;
    const Pose T_ee_tf = planar_pose(0, 0, 0.3, 120);
    Twist V;
    V << 25, 0.4, 0, 0, 0, 0.05;
    for (long i = 0; i < n; ++i, q(0) += 1e-7) {
      acc += robot::task_twist_to_joint_velocities(model, q, T_ee_tf, V, JointVec::Ones()).qdot(0);
    }
  } else if (std::strcmp(kernel, "safety_check") == 0) {
    safety::SafetySupervisor sup;
    safety::TaskLimits limits;
    limits.vision.required = true;
    limits.contact.required = true;
    sup.set_task_limits(limits, 0);
    safety::SafetyInputs in;
    in.ft.sequence = 1;
    in.ft.status = sk::SchunkStatus::ok;
    in.ft.age_us = 9'000;
    in.ft.W_fs_raw = Wrench::Constant(12.0);
    in.ft.W_fs = Wrench::Constant(10.0);
    in.W_tf << 0, 30, 0, 0, 0, 0;
    in.q = q;
    in.qdot = in.qdot_cmd = JointVec::Constant(0.05);
    in.V_tf_cmd << 25, 0, 0, 0, 0, 0.1;
    in.vision = {true, 50'000};
    for (long i = 0; i < n; ++i) {
      in.cycle = static_cast<std::uint64_t>(i);
      in.now_us = i * 10'000;
      const safety::SafetyVerdict v = sup.check(in);
      acc += v.speed_scale + (v.tripped ? 1e6 : 0.0);
    }
  } else if (std::strcmp(kernel, "stage_monitor") == 0) {
    rt::ControlMonitor monitor(rt::kControlBudget);
    rt::DegradationPolicy policy;
    for (long i = 0; i < n; ++i) {
      const TimeUs t = i * 10'000;
      monitor.release(t);
      monitor.begin_cycle(t);
      TimeUs now = t;
      for (std::size_t s = 0; s < rt::ControlMonitor::kStages; ++s) {
        now += 10 + static_cast<TimeUs>(s) + i % 7;
        monitor.end_stage(static_cast<rt::ControlStage>(s), now);
      }
      const rt::CycleReport r = monitor.end_cycle(now);
      acc += static_cast<double>(policy.update(r.overrun, r.cycle).consecutive_overruns) + r.duration_us;
    }
  } else {
    std::fprintf(stderr, "unknown kernel %s\n", kernel);
    return 2;
  }
  std::printf("%s x %ld: checksum %.6g\n", kernel, n, acc);
  return 0;
}
