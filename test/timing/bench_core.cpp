// Google Benchmark figures for the control partition's building blocks: mailboxes, KUKA361
// kinematics, the twist -> joint velocity solve, the Butterworth filters and the force pipeline.
//   build/host/bin/bench_core --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <cstdint>

#include "core/butterworth.hpp"
#include "core/frames.hpp"
#include "force/force_pipeline.hpp"
#include "robot/joint_velocity.hpp"
#include "robot/kuka361.hpp"
#include "rt/latest_mailbox.hpp"
#include "rt/spsc_ring.hpp"

namespace {

using namespace visforce;

// A message of the size of a control-state record (q, pose, wrench, twist, ...): 128 bytes.
struct Message {
  double words[16];
};

Message make_message(std::uint64_t i) {
  Message m{};
  for (int k = 0; k < 16; ++k) m.words[k] = static_cast<double>(i + static_cast<std::uint64_t>(k));
  return m;
}

void BM_MailboxWrite(benchmark::State& state) {
  rt::LatestMailbox<Message> mb;
  Message m = make_message(1);
  TimeUs t = 0;
  for (auto _ : state) {
    m.words[0] = static_cast<double>(t);
    mb.write(m, ++t);
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_MailboxWrite);

void BM_MailboxReadNew(benchmark::State& state) {
  // fetch() of a new message and a copy out; the write that makes it new is timed separately
  // (BM_MailboxWrite) and subtracted from this pair in the report.
  rt::LatestMailbox<Message> mb;
  const Message m = make_message(2);
  Message out{};
  TimeUs t = 0;
  for (auto _ : state) {
    mb.write(m, ++t);
    const rt::ReadInfo info = mb.read(out, t, 1000);
    benchmark::DoNotOptimize(info);
    benchmark::DoNotOptimize(out);
  }
}
BENCHMARK(BM_MailboxReadNew);

void BM_MailboxReadUnchanged(benchmark::State& state) {
  rt::LatestMailbox<Message> mb;
  mb.write(make_message(3), 1);
  Message out{};
  for (auto _ : state) {
    const rt::ReadInfo info = mb.read(out, 2, 1000);
    benchmark::DoNotOptimize(info);
    benchmark::DoNotOptimize(out);
  }
}
BENCHMARK(BM_MailboxReadUnchanged);

void BM_RingPushPop(benchmark::State& state) {
  rt::SpscRing<Message, 64> ring;
  rt::SpscRing<Message, 64>::Message out;
  const Message m = make_message(4);
  TimeUs t = 0;
  for (auto _ : state) {
    ring.push(m, ++t);
    benchmark::DoNotOptimize(ring.pop(out));
    benchmark::DoNotOptimize(out);
  }
}
BENCHMARK(BM_RingPushPop);

JointVec sample_q() {
  JointVec q;
  q << 0.3, 0.4, 1.0, -0.2, 0.6, 0.5;
  return q;
}

void BM_Fk(benchmark::State& state) {
  const robot::Kuka361 model(robot::kComradeSigns);
  JointVec q = sample_q();
  for (auto _ : state) {
    benchmark::DoNotOptimize(q);
    const Pose T = model.fk(q);
    benchmark::DoNotOptimize(T);
    q[0] += 1e-9;
  }
}
BENCHMARK(BM_Fk);

void BM_FkAndJacobians(benchmark::State& state) {
  const robot::Kuka361 model;
  JointVec q = sample_q();
  for (auto _ : state) {
    benchmark::DoNotOptimize(q);
    const robot::Kinematics k = model.kinematics(q);
    benchmark::DoNotOptimize(k);
    q[0] += 1e-9;
  }
}
BENCHMARK(BM_FkAndJacobians);

void BM_TwistToJointSolve(benchmark::State& state) {
  const robot::Kuka361 model;
  const Mat6 J = model.jacobian_ee(sample_q());
  Twist V;
  V << 10, -5, 2, 0.01, 0.02, 0.05;
  const JointVec limits = JointVec::Ones();
  for (auto _ : state) {
    benchmark::DoNotOptimize(V);
    const robot::JointVelocityCommand c = robot::twist_to_joint_velocities(J, V, limits);
    benchmark::DoNotOptimize(c);
    V[0] += 1e-9;
  }
}
BENCHMARK(BM_TwistToJointSolve);

void BM_TaskTwistToJointVelocities(benchmark::State& state) {
  // Fig. 3.4 end to end: Jacobian at q, V_tf -> V_ee (A.9), DLS solve, limit scaling.
  const robot::Kuka361 model;
  JointVec q = sample_q();
  const Pose T_ee_tf = planar_pose(0, 0, 0.7, 180);
  Twist V;
  V << 10, -5, 2, 0.01, 0.02, 0.05;
  for (auto _ : state) {
    benchmark::DoNotOptimize(q);
    const robot::JointVelocityCommand c =
        robot::task_twist_to_joint_velocities(model, q, T_ee_tf, V, JointVec::Ones());
    benchmark::DoNotOptimize(c);
    q[0] += 1e-9;
  }
}
BENCHMARK(BM_TaskTwistToJointVelocities);

void BM_ButterworthStep(benchmark::State& state) {
  Biquad f(*butterworth_lowpass2(100.0, 2.5));
  double x = 1.0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(x);
    benchmark::DoNotOptimize(f.step(x));
  }
}
BENCHMARK(BM_ButterworthStep);

void BM_WrenchFilterStep(benchmark::State& state) {
  WrenchFilter f(*butterworth_lowpass2(100.0, 2.5));
  Wrench x = Wrench::Constant(3.0);
  for (auto _ : state) {
    benchmark::DoNotOptimize(x);
    benchmark::DoNotOptimize(f.step(x));
  }
}
BENCHMARK(BM_WrenchFilterStep);

void BM_ForcePipelineStep(benchmark::State& state) {
  force::ForceCalibration cal;
  cal.tool = {1.2, Vec3(0, 0, 60)};
  force::ForcePipeline pipe(cal, *butterworth_lowpass2(100.0, 2.5));
  Wrench raw;
  raw << 1, 2, 20, 100, -50, 3;
  const Mat3 R = rot_x(3.0);
  const Pose T_fs_tf = planar_pose(0, 0, 0.5, 150);
  for (auto _ : state) {
    benchmark::DoNotOptimize(raw);
    const auto s = pipe.step(raw, R, T_fs_tf);
    benchmark::DoNotOptimize(s);
  }
}
BENCHMARK(BM_ForcePipelineStep);

}  // namespace

BENCHMARK_MAIN();
