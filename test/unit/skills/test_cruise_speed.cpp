// The adaptive cruise speed's planner against hand calculations: the joint rates of the feed
// reproduce the unit twists through the Jacobian; a wrist-only robot's cap is q̇max/|φ'|; the
// planned speed is √(cap² + 2·a·d) before a station and the cap at it; the force cap is
// √(c_f/κ); the turn's build-up binds through the acceleration limit.
#include <gtest/gtest.h>

#include <cmath>

#include "no_allocation.hpp"
#include "robot/joint_velocity.hpp"
#include "robot/kuka361.hpp"
#include "skills/cruise_speed.hpp"

namespace visforce::skills {
namespace {

// A robot whose wrist (joint 6) alone turns the end effector and which needs no joint for the
// tool speed: the caps are those of the end-effector turn alone.
FeedJointRates wrist_only() {
  FeedJointRates r;
  r.ok = true;
  r.per_turn(5) = 1.0;
  return r;
}

path::SpeedPreview preview_with_turn_from(int station, double turn, int n = path::kPreviewStations) {
  path::SpeedPreview p;
  p.station_mm = 4.0;
  p.n_kappa = n;
  p.n_turn = n;
  for (int i = 0; i < n; ++i) p.ee_turn[i] = static_cast<float>(i >= station ? turn : 0.0);
  return p;
}

TEST(CruiseSpeed, FeedJointRatesReproduceTheUnitTwists) {
  const robot::Kuka361 robot;
  JointVec q;
  q << 0.3, 0.5, 1.1, -0.4, -1.0, 0.7;
  const Mat6 J = robot.jacobian_ee(q);
  Pose T_ee_tf = Pose::Identity();
  T_ee_tf.translation() = Vec3(0.0, 0.0, 600.0);
  T_ee_tf.linear() = Eigen::AngleAxisd(0.4, Vec3::UnitZ()).toRotationMatrix();
  const FeedJointRates r = feed_joint_rates(J, T_ee_tf);
  ASSERT_TRUE(r.ok);
  Twist speed = Twist::Zero(), turn = Twist::Zero();
  speed(0) = 1.0;
  turn(5) = 1.0;
  EXPECT_LT((J * r.per_speed - robot::task_twist_to_ee(T_ee_tf, speed)).norm(), 1e-9);
  EXPECT_LT((J * r.per_turn - robot::task_twist_to_ee(T_ee_tf, turn)).norm(), 1e-9);
  EXPECT_FALSE(feed_joint_rates(Mat6::Zero(), T_ee_tf).ok);
}

TEST(CruiseSpeed, AWristOnlyRobotIsCappedAtItsRateOverTheTurn) {
  CruiseConfig c;
  c.speed_share = 1.0;
  c.qddot_max = JointVec::Constant(1e9);  // no acceleration limit
  c.max_accel = 500.0;
  const path::SpeedPreview p = preview_with_turn_from(8, 0.025);
  CruiseLimit what = CruiseLimit::setpoint;
  EXPECT_NEAR(station_cap(p, 9, wrist_only(), c, &what), 40.0, 1e-4);
  EXPECT_EQ(what, CruiseLimit::joint_speed);
  // 32 mm before the turn, less the 6 mm travelled since the preview: √(40² + 2·500·26).
  CruisePlan plan;
  EXPECT_NO_ALLOCATION(plan = plan_cruise(p, 6.0, 200.0, wrist_only(), c));
  EXPECT_NEAR(plan.target, std::sqrt(1600.0 + 2.0 * 500.0 * 26.0), 1e-3);
  EXPECT_EQ(plan.station, 8);
  EXPECT_EQ(plan.limit, CruiseLimit::joint_speed);
  EXPECT_DOUBLE_EQ(plan.accel, 500.0);
  // At the turn: the cap itself; and a set-point below everything stays the set-point.
  EXPECT_NEAR(plan_cruise(p, 32.0, 150.0, wrist_only(), c).target, 40.0, 1e-4);
  const CruisePlan slow = plan_cruise(p, 0.0, 30.0, wrist_only(), c);
  EXPECT_DOUBLE_EQ(slow.target, 30.0);
  EXPECT_EQ(slow.limit, CruiseLimit::setpoint);
}

TEST(CruiseSpeed, TheTurnBuildingUpBindsThroughTheAccelerationLimit) {
  CruiseConfig c;
  c.speed_share = 1.0;
  c.accel_share = 0.5;
  c.qddot_max = JointVec::Constant(6.0);
  // φ' rises by 0.004 rad/mm per 4 mm station: dφ'/ds = 0.001 rad/mm², so v²·0.001 <= 3.
  path::SpeedPreview p = preview_with_turn_from(0, 0.0);
  for (int i = 0; i < p.n_turn; ++i) p.ee_turn[i] = static_cast<float>(0.004 * i);
  CruiseLimit what = CruiseLimit::setpoint;
  const double cap = station_cap(p, 1, wrist_only(), c, &what);
  EXPECT_NEAR(cap, std::sqrt(3.0 / 0.001), 1e-2);
  EXPECT_EQ(what, CruiseLimit::joint_accel);
}

TEST(CruiseSpeed, TheForceCapIsTheRootOfTheCoefficientOverTheCurvature) {
  CruiseConfig c;
  c.force_coeff = 0.5 * 30.0 * 2.0 * 4.0 * 0.09 / 0.07;  // ΔF 5 N at K^tr 2, K^f 4, k_inv 0.09, ρ 0.07
  path::SpeedPreview p;
  p.station_mm = 4.0;
  p.n_kappa = 4;
  p.kappa[2] = -1.0f / 30.0f;
  CruiseLimit what = CruiseLimit::setpoint;
  EXPECT_NEAR(station_cap(p, 2, FeedJointRates{}, c, &what), std::sqrt(c.force_coeff * 30.0), 1e-3);
  EXPECT_EQ(what, CruiseLimit::curve_force);
  EXPECT_EQ(station_cap(p, 1, FeedJointRates{}, c), std::numeric_limits<double>::infinity());
}

TEST(CruiseSpeed, TheTangentialAccelerationComesFromTheJoints) {
  CruiseConfig c;
  c.accel_share = 0.5;
  c.qddot_max = JointVec::Constant(3.0);
  FeedJointRates r;
  r.ok = true;
  r.per_speed(1) = 0.002;  // 2 mrad/s per mm/s on joint 2
  const CruisePlan plan = plan_cruise(path::SpeedPreview{}, 0.0, 100.0, r, c);
  EXPECT_NEAR(plan.accel, 0.5 * 3.0 / 0.002, 1e-9);  // 750 mm/s²
  EXPECT_DOUBLE_EQ(plan.target, 100.0);
}

}  // namespace
}  // namespace visforce::skills
