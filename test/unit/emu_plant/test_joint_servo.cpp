// Joint servo dynamics against the analytic responses of a delayed first-order lag.
#include <gtest/gtest.h>

#include <cmath>

#include "no_allocation.hpp"
#include "plant/joint_servo.hpp"

namespace visforce::emu {
namespace {

JointServoParams unlimited() {
  JointServoParams p;
  p.acceleration_limit = JointVec::Constant(1e9);
  p.velocity_limit = JointVec::Constant(1e9);
  return p;
}

TEST(JointServo, StepResponseIsADelayedFirstOrderLag) {
  const JointServoParams p = unlimited();
  JointServo s(p);
  JointVec cmd = JointVec::Zero();
  cmd(0) = 0.5;
  cmd(5) = -0.2;
  s.command(cmd);
  const double tau = p.time_constant_s, td = p.delay_s;
  for (int i = 1; i <= 100; ++i) {
    s.advance(0.001);
    const double t = 0.001 * i, tp = std::max(0.0, t - td);
    const double v = 1.0 - std::exp(-tp / tau);
    const double q = tp - tau * (1.0 - std::exp(-tp / tau));
    EXPECT_NEAR(s.qd()(0), 0.5 * v, 1e-12) << t;
    EXPECT_NEAR(s.qd()(5), -0.2 * v, 1e-12) << t;
    EXPECT_NEAR(s.q()(0), 0.5 * q, 1e-12) << t;
  }
  EXPECT_EQ(s.q()(1), 0.0);
}

TEST(JointServo, AccelerationAndVelocityLimits) {
  JointServoParams p;
  p.delay_s = 0.0;
  JointServo s(p);
  JointVec cmd = JointVec::Constant(5.0);
  s.command(cmd);
  s.advance(0.1);
  // Ramping at the acceleration limit: 3 rad/s² on axes 1-3, 6 on 4-6.
  EXPECT_NEAR(s.qd()(0), 0.3, 1e-9);
  EXPECT_NEAR(s.qd()(3), 0.6, 1e-9);
  s.advance(1.0);
  EXPECT_NEAR(s.qd()(0), 1.0, 1e-12);  // saturated at the velocity limit
  EXPECT_NEAR(s.qd()(4), 1.0, 1e-12);
}

TEST(JointServo, CommandsAtOneHundredHertzThroughTheDelay) {
  JointServoParams p = unlimited();
  p.time_constant_s = 0.0;  // pure delay
  JointServo s(p);
  double expected = 0.0;
  for (int k = 0; k < 50; ++k) {
    JointVec cmd = JointVec::Zero();
    cmd(2) = 0.01 * k;
    s.command(cmd);
    s.advance(0.01);
    // Each command acts for 10 ms, starting 2 ms late: the previous one acts for 2 ms.
    expected += (k > 0 ? 0.01 * (k - 1) * 0.002 : 0.0) + 0.01 * k * 0.008;
  }
  EXPECT_NEAR(s.q()(2), expected, 1e-12);
}

TEST(JointServo, BacklashDelaysTheLinkAfterAReversal) {
  JointServoParams p = unlimited();
  p.time_constant_s = 0.0;
  p.delay_s = 0.0;
  p.backlash = JointVec::Constant(0.002);
  JointServo s(p);
  JointVec cmd = JointVec::Zero();
  cmd(0) = 0.1;
  s.command(cmd);
  s.advance(0.1);  // motor 0.01 rad; link trails by half the band
  EXPECT_NEAR(s.q_motor()(0), 0.01, 1e-12);
  EXPECT_NEAR(s.q()(0), 0.009, 1e-12);
  cmd(0) = -0.1;
  s.command(cmd);
  s.advance(0.015);  // the motor crosses the 2 mrad band in 20 ms: the link has not moved
  EXPECT_NEAR(s.q()(0), 0.009, 1e-12);
  s.advance(0.015);  // 10 ms past the band: link moved 1 mrad back
  EXPECT_NEAR(s.q()(0), 0.008, 1e-12);
  EXPECT_NEAR(s.q_motor()(0), 0.007, 1e-12);
}

TEST(JointServo, RejectsACoarseStepAndDoesNotAllocate) {
  JointServoParams p;
  p.step_s = 0.002;
  EXPECT_THROW(JointServo{p}, std::invalid_argument);
  JointServo s;
  EXPECT_NO_ALLOCATION({
    for (int k = 0; k < 100; ++k) {
      s.command(JointVec::Constant(0.01 * k));
      s.advance(0.01);
    }
  });
}

}  // namespace
}  // namespace visforce::emu
