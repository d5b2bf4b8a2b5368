// Force processing (§3.4): the simulated sensor readings are computed here by statics in abs
// (the weight acts at the centre of mass, the contact force at the tool tip), independently of
// the fs-frame formulas of the implementation.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "core/butterworth.hpp"
#include "core/frames.hpp"
#include "core/units.hpp"
#include "force/force_pipeline.hpp"
#include "no_allocation.hpp"

namespace visforce::force {
namespace {

// A sensor somewhere in the workspace with an arbitrary orientation.
Pose random_sensor_pose(std::mt19937& gen) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const Vec3 axis = Vec3(u(gen), u(gen), u(gen)).normalized();
  return make_pose(Eigen::AngleAxisd(kPi * u(gen), axis).toRotationMatrix(),
                   Vec3(800 * u(gen), 800 * u(gen), 1500 + 300 * u(gen)));
}

// What the sensor reads (the load applied to its tool side, moments about the fs origin) when the
// tool of mass m with centre of mass c_fs hangs on it at T_abs_fs, a contact force F_c_abs acts
// at p_contact_fs, and the sensor itself has the offset `offset`. Statics in abs, then the
// result is put on fs's axes.
Wrench simulated_reading(const Pose& T_abs_fs, double m, const Vec3& c_fs, const Vec3& F_c_abs,
                         const Vec3& p_contact_fs, const Wrench& offset) {
  const Vec3 g_abs(0, 0, -9.80665);
  const Vec3 o = T_abs_fs.translation();
  const Vec3 weight = m * g_abs;
  const Vec3 F_abs = weight + F_c_abs;
  const Vec3 M_abs = (T_abs_fs * c_fs - o).cross(weight) + (T_abs_fs * p_contact_fs - o).cross(F_c_abs);
  const Mat3 Rt = T_abs_fs.linear().transpose();
  Wrench W;
  W << Rt * F_abs, Rt * M_abs;
  return W + offset;
}

TEST(ToolGravity, HandCases) {
  const ToolLoad tool{2.0, Vec3(0, 0, 100)};
  const Vec3 g(0, 0, -kStandardGravity);
  const double w = 2.0 * kStandardGravity;  // 19.6133 N
  // Sensor z pointing down, centre of mass straight below: pure pull along +z_fs, no moment.
  Wrench W = tool_gravity_wrench_fs(tool, rot_x(kPi), g);
  EXPECT_TRUE(W.isApprox((Wrench() << 0, 0, w, 0, 0, 0).finished(), 1e-12));
  // Sensor z horizontal (= abs x), x_fs = −z_abs: the weight is +x_fs and the 100 mm lever
  // gives 100·w N·mm about y_fs.
  W = tool_gravity_wrench_fs(tool, rot_y(kPi / 2), g);
  Wrench want;
  want << w, 0, 0, 0, 100 * w, 0;
  EXPECT_LT((W - want).norm(), 1e-9);
  // A massless tool weighs nothing.
  EXPECT_TRUE(tool_gravity_wrench_fs(ToolLoad{}, rot_y(0.3), g).isZero(0));
}

TEST(ForcePipeline, ToolReadsZeroAtEveryOrientationAfterCompensation) {
  std::mt19937 gen(31);
  const double m = 1.7;
  const Vec3 c_fs(12.0, -8.0, 95.0);
  Wrench offset;
  offset << 3.1, -2.2, 7.5, 150.0, -80.0, 40.0;

  ForceCalibration cal;
  cal.tool = {m, c_fs};
  ForcePipeline pipe(cal, *butterworth_lowpass2(100.0, 2.5));
  // Tare once, at one orientation, with no contact.
  const Pose T_rest = random_sensor_pose(gen);
  pipe.tare(simulated_reading(T_rest, m, c_fs, Vec3::Zero(), Vec3::Zero(), offset),
            T_rest.linear());
  EXPECT_LT((pipe.calibration().bias_fs - offset).norm(), 1e-9);

  for (int i = 0; i < 200; ++i) {
    const Pose T_abs_fs = random_sensor_pose(gen);
    const Wrench raw = simulated_reading(T_abs_fs, m, c_fs, Vec3::Zero(), Vec3::Zero(), offset);
    // The raw reading does depend on the orientation: the compensation has work to do.
    const Wrench W = compensate(raw, pipe.calibration(), T_abs_fs.linear());
    EXPECT_LT(W.head<3>().norm(), 1e-10);
    EXPECT_LT(W.tail<3>().norm(), 1e-8);
    pipe.restart();
    const auto s = pipe.step(raw, T_abs_fs.linear(), Pose::Identity());
    ASSERT_TRUE(s.ok());
    EXPECT_LT(s->W_tf.norm(), 1e-8);
  }
}

TEST(ForcePipeline, WrongMassLeavesAnOrientationDependentResidual) {
  // The check above can fail: compensating with 10 % too little mass leaves 10 % of the weight.
  const double m = 2.0;
  const Vec3 c_fs(0, 0, 100);
  ForceCalibration cal;
  cal.tool = {0.9 * m, c_fs};
  const Pose T = make_pose(rot_x(kPi), Vec3(0, 0, 1000));
  const Wrench raw = simulated_reading(T, m, c_fs, Vec3::Zero(), Vec3::Zero(), Wrench::Zero());
  EXPECT_NEAR(compensate(raw, cal, T.linear())[2], 0.1 * m * kStandardGravity, 1e-9);
}

TEST(ForcePipeline, ContactAtTheToolTipMapsToTheTaskFrame) {
  // Tool tip 150 mm below the sensor; the task frame sits at the tip, turned 90° about z_fs.
  // The environment pushes the tip with 10 N along y_fs. With R_fs_tf = Rz(90°), x_tf = y_fs:
  // the task frame sees +10 N along x_tf and no moment (the force acts at its origin).
  const double m = 1.2;
  const Vec3 c_fs(0, 0, 60), tip_fs(0, 0, 150);
  ForceCalibration cal;
  cal.tool = {m, c_fs};
  ForcePipeline pipe(cal, *butterworth_lowpass2(100.0, 5.0));
  const Pose T_abs_fs = make_pose(rot_x(kPi) * rot_z(0.4), Vec3(600, 100, 900));
  Wrench offset;
  offset << -1, 2, -3, 40, 50, -60;
  pipe.tare(simulated_reading(T_abs_fs, m, c_fs, Vec3::Zero(), Vec3::Zero(), offset),
            T_abs_fs.linear());

  const Pose T_fs_tf = make_pose(rot_z(kPi / 2), tip_fs);
  const Vec3 F_c_fs(0, 10, 0);
  const Vec3 F_c_abs = T_abs_fs.linear() * F_c_fs;
  const Wrench raw = simulated_reading(T_abs_fs, m, c_fs, F_c_abs, tip_fs, offset);
  Wrench want_tf;
  want_tf << 10, 0, 0, 0, 0, 0;
  for (int n = 0; n < 20; ++n) {
    const auto s = pipe.step(raw, T_abs_fs.linear(), T_fs_tf);
    ASSERT_TRUE(s.ok());
    EXPECT_LT((s->W_tf - want_tf).norm(), 1e-9) << n;
    // In fs the same force has a moment 150 mm × 10 N about x_fs.
    Wrench want_fs;
    want_fs << 0, 10, 0, -1500, 0, 0;
    EXPECT_LT((s->W_fs_contact - want_fs).norm(), 1e-9);
  }
}

TEST(ForcePipeline, ContactAnywhereMatchesStatics) {
  // Random poses, tips, task frames and forces: W_tf = [R_tf_fs·F; (p − o_tf) × F] on tf axes.
  std::mt19937 gen(32);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  ForceCalibration cal;
  cal.tool = {0.8, Vec3(5, 5, 70)};
  ForcePipeline pipe(cal, *butterworth_lowpass2(100.0, 10.0));
  for (int i = 0; i < 100; ++i) {
    const Pose T_abs_fs = random_sensor_pose(gen);
    const Vec3 tip_fs(30 * u(gen), 30 * u(gen), 120 + 50 * u(gen));
    const Pose T_fs_tf = make_pose(Eigen::AngleAxisd(3 * u(gen), Vec3(u(gen), u(gen), 1).normalized())
                                       .toRotationMatrix(),
                                   Vec3(20 * u(gen), 20 * u(gen), 150));
    const Vec3 F_abs(20 * u(gen), 20 * u(gen), 20 * u(gen));
    pipe.set_calibration(cal);
    const Wrench raw =
        simulated_reading(T_abs_fs, 0.8, Vec3(5, 5, 70), F_abs, tip_fs, Wrench::Zero());
    pipe.restart();
    const auto s = pipe.step(raw, T_abs_fs.linear(), T_fs_tf);
    ASSERT_TRUE(s.ok());
    const Pose T_abs_tf = T_abs_fs * T_fs_tf;
    const Mat3 Rt = T_abs_tf.linear().transpose();
    Wrench want;
    want << Rt * F_abs, Rt * ((T_abs_fs * tip_fs - T_abs_tf.translation()).cross(F_abs));
    EXPECT_LT((s->W_tf - want).norm(), 1e-8 * (1 + want.norm()));
  }
}

TEST(ForcePipeline, FiltersInTheSensorFrameWithoutAStartTransient) {
  ForceCalibration cal;  // massless tool, no offset: the pipeline output is the filter's
  const BiquadCoefficients c = *butterworth_lowpass2(100.0, 2.5);
  ForcePipeline pipe(cal, c);
  WrenchFilter reference(c);
  Wrench first;
  first << 5, -5, 20, 100, 0, -100;
  reference.reset_to(first);
  std::mt19937 gen(33);
  std::normal_distribution<double> noise(0.0, 1.5);
  for (int n = 0; n < 300; ++n) {
    Wrench raw = first;
    if (n >= 100) raw[2] = 40.0;  // a force step
    if (n > 0) {
      for (int k = 0; k < 6; ++k) raw[k] += noise(gen);
    }
    const auto s = pipe.step(raw, Mat3::Identity(), Pose::Identity());
    ASSERT_TRUE(s.ok());
    const Wrench want = reference.step(raw);
    EXPECT_LT((s->W_fs_filtered - want).norm(), 1e-12) << n;
    if (n == 0) {
      EXPECT_LT((s->W_fs_filtered - first).norm(), 1e-12);  // bumpless start
    }
  }
}

TEST(ForcePipeline, RejectsNonFiniteReadingsWithoutTouchingTheState) {
  ForcePipeline pipe(ForceCalibration{}, *butterworth_lowpass2(100.0, 5.0));
  Wrench ok = Wrench::Constant(3.0);
  ASSERT_TRUE(pipe.step(ok, Mat3::Identity(), Pose::Identity()).ok());
  Wrench bad = ok;
  bad[4] = NAN;
  EXPECT_EQ(pipe.step(bad, Mat3::Identity(), Pose::Identity()).error(), Status::invalid_argument);
  const auto s = pipe.step(ok, Mat3::Identity(), Pose::Identity());
  ASSERT_TRUE(s.ok());
  EXPECT_TRUE(s->W_fs_filtered.allFinite());
  EXPECT_LT((s->W_fs_filtered - ok).norm(), 1e-12);
}

TEST(BiasEstimator, AveragesRestReadingsAtSeveralOrientations) {
  std::mt19937 gen(34);
  std::normal_distribution<double> noise(0.0, 0.5);
  const ToolLoad tool{1.5, Vec3(10, 0, 80)};
  Wrench offset;
  offset << 1, 2, 3, 4, 5, 6;
  BiasEstimator est;
  EXPECT_EQ(est.bias().error(), Status::not_ready);
  const int n = 4000;
  for (int i = 0; i < n; ++i) {
    const Pose T = random_sensor_pose(gen);
    Wrench raw = simulated_reading(T, tool.mass_kg, tool.com_fs, Vec3::Zero(), Vec3::Zero(), offset);
    for (int k = 0; k < 6; ++k) raw[k] += noise(gen);
    est.add(raw, T.linear(), tool, Vec3(0, 0, -kStandardGravity));
  }
  EXPECT_EQ(est.count(), static_cast<std::uint32_t>(n));
  ASSERT_TRUE(est.bias().ok());
  EXPECT_LT((*est.bias() - offset).cwiseAbs().maxCoeff(), 5 * 0.5 / std::sqrt(n));
  est.reset();
  EXPECT_EQ(est.count(), 0u);
}

TEST(ForcePipeline, StepsWithoutAllocating) {
  ForceCalibration cal;
  cal.tool = {1.0, Vec3(0, 0, 50)};
  ForcePipeline pipe(cal, *butterworth_lowpass2(100.0, 2.5));
  const Wrench raw = Wrench::Constant(2.0);
  const Pose T_fs_tf = make_pose(rot_z(0.5), Vec3(0, 0, 150));
  Wrench out = Wrench::Zero();
  EXPECT_NO_ALLOCATION({
    pipe.tare(raw, rot_x(kPi));
    for (int n = 0; n < 100; ++n) {
      const auto s = pipe.step(raw, rot_x(kPi + 0.001 * n), T_fs_tf);
      if (s.ok()) out = s->W_tf;
    }
    pipe.set_filter(*butterworth_lowpass2(100.0, 10.0));
  });
  EXPECT_TRUE(out.allFinite());
}

}  // namespace
}  // namespace visforce::force
