// KUKA361 scalings against numbers computed by hand from the facts file, their round trips, and
// the enable / brake / stop sequencing with recording test doubles of the HAL interfaces.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "core/units.hpp"
#include "kuka361/drives.hpp"
#include "no_allocation.hpp"

namespace {

using namespace visforce;
using namespace visforce::hal;
using namespace visforce::hal::kuka361;

TEST(Kuka361Scaling, FactsTable) {
  // Facts: volts per rad/s, offsets, ratios, encoder offsets, sign vector [-1, 1, 1, -1, 1, -1].
  const double k[6] = {2.5545, 2.67804, 1.37350, 2.34301, 2.0058, 3.3786};
  const double off[6] = {-0.04464, -0.04684, -0.07839, -0.05163, -0.04829, -0.05351};
  const double n[6] = {94.14706, -103.23529, 51.44118, 175, 150, 131.64395};
  const std::int32_t enc[6] = {1000004, 1000000, 1000002, 449784, 1035056, 1230656};
  const int s[6] = {-1, 1, 1, -1, 1, -1};
  for (std::size_t i = 0; i < 6; ++i) {
    EXPECT_EQ(kAxesParameters[i].volts_per_rad_s, k[i]);
    EXPECT_EQ(kAxesParameters[i].drive_offset_v, off[i]);
    EXPECT_EQ(kAxesParameters[i].gear_ratio, n[i]);
    EXPECT_EQ(kAxesParameters[i].encoder_offset, enc[i]);
    EXPECT_EQ(kOrocosHardwareSigns[i], s[i]);
    EXPECT_LT(kAxesParameters[i].q_min_rad, 0.0);
    EXPECT_GT(kAxesParameters[i].q_max_rad, 0.0);
  }
}

TEST(Kuka361Scaling, HandComputedValues) {
  // axis 3 (sign +1): 0.5 rad/s -> 1.37350 * 0.5 - 0.07839 = 0.60836 V
  EXPECT_NEAR(volts_from_velocity(2, 0.5), 0.60836, 1e-12);
  // axis 1 (sign -1): 0.5 rad/s -> 2.5545 * -0.5 - 0.04464 = -1.32189 V
  EXPECT_NEAR(volts_from_velocity(0, 0.5), -1.32189, 1e-12);
  // zero velocity still outputs the drive offset
  EXPECT_NEAR(volts_from_velocity(5, 0.0), -0.05351, 1e-15);
  // axis 1: one motor revolution past the offset = 2*pi/94.14706 rad at the joint, sign -1
  EXPECT_NEAR(joint_from_ticks(0, 1000004 + 4096), -2.0 * kPi / 94.14706, 1e-12);
  // axis 2: the negative ratio turns the other way, sign +1
  EXPECT_NEAR(joint_from_ticks(1, 1000000 + 4096), -2.0 * kPi / 103.23529, 1e-12);
  // axis 4: 1000 ticks below the offset, ratio 175, sign -1: +1000 * 2pi / (175 * 4096)
  EXPECT_NEAR(joint_from_ticks(3, 449784 - 1000), 1000.0 * 2.0 * kPi / (175.0 * 4096.0), 1e-15);
  for (std::size_t i = 0; i < 6; ++i) EXPECT_EQ(joint_from_ticks(i, kAxesParameters[i].encoder_offset), 0.0);
}

TEST(Kuka361Scaling, SignsAreAParameter) {
  // Hardware signs give the joint as the encoder and gear count it; the OROCOS vector flips 1, 4, 6.
  for (std::size_t i = 0; i < 6; ++i) {
    const std::int32_t t = kAxesParameters[i].encoder_offset + 5000;
    EXPECT_EQ(joint_from_ticks(i, t, kOrocosHardwareSigns), kOrocosHardwareSigns[i] * joint_from_ticks(i, t, kHardwareSigns));
    EXPECT_NEAR(volts_from_velocity(i, 0.3, kHardwareSigns) - kAxesParameters[i].drive_offset_v,
                kOrocosHardwareSigns[i] * (volts_from_velocity(i, 0.3) - kAxesParameters[i].drive_offset_v), 1e-15);
  }
  EXPECT_GT(joint_from_ticks(0, 1000004 + 4096, kHardwareSigns), 0.0);  // ratio +94: ticks up, joint up
  EXPECT_LT(joint_from_ticks(1, 1000000 + 4096, kHardwareSigns), 0.0);  // ratio -103: the other way
}

TEST(Kuka361Scaling, RoundTrips) {
  std::uint64_t x = 12345;
  for (int n = 0; n < 2000; ++n) {
    x = x * 6364136223846793005ull + 1442695040888963407ull;
    const std::size_t axis = (x >> 60) % 6;
    const auto delta = static_cast<std::int32_t>((x >> 20) % 400001) - 200000;
    const std::int32_t ticks = kAxesParameters[axis].encoder_offset + delta;
    EXPECT_EQ(ticks_from_joint(axis, joint_from_ticks(axis, ticks)), ticks);
    const double qd = static_cast<double>((x >> 8) % 2001) / 1000.0 - 1.0;
    EXPECT_NEAR(velocity_from_volts(axis, volts_from_velocity(axis, qd)), qd, 1e-12);
    const double v = static_cast<double>((x >> 12) % 20001) / 1000.0 - 10.0;
    EXPECT_NEAR(volts_from_velocity(axis, velocity_from_volts(axis, v)), v, 1e-12);
  }
}

TEST(Kuka361Scaling, LimitsAndClamping) {
  JointVec qd;
  qd << 0.3, -2.0, 1.0, 5.0, -0.2, std::numeric_limits<double>::quiet_NaN();
  const DriveCommand c = drive_command(qd);
  EXPECT_EQ(c.velocity_limited, 0b101010);  // axes 2, 4 beyond 1 rad/s; axis 6 not finite
  EXPECT_NEAR(c.volts[1], volts_from_velocity(1, -1.0), 1e-15);
  EXPECT_NEAR(c.volts[3], volts_from_velocity(3, 1.0), 1e-15);
  EXPECT_EQ(c.volts[5], 0.0);
  EXPECT_EQ(c.voltage_clamped, 0);
  // With a looser velocity limit the ±10 V clamp acts: axis 6 at 4 rad/s wants 13.5 V.
  JointVec fast = JointVec::Zero();
  fast(5) = -4.0;
  const DriveCommand d = drive_command(fast, 5.0);
  EXPECT_EQ(d.voltage_clamped, 0b100000);
  EXPECT_EQ(d.volts[5], 10.0);
}

// ---- sequencing ----

struct FakeAnalog final : AnalogOut {
  AnalogVolts last{};
  int writes = 0;
  bool fail = false;
  HalStatus write(const AnalogVolts& v) override {
    ++writes;
    if (fail) return HalStatus::io_error;
    last = v;
    return HalStatus::ok;
  }
  double max_abs_volts() const override { return 10.0; }
};
struct FakeEncoders final : EncoderIn {
  EncoderSample sample{};
  bool fail = false;
  FakeEncoders() {
    for (std::size_t i = 0; i < 6; ++i) sample.ticks[i] = kAxesParameters[i].encoder_offset;
  }
  HalStatus read(EncoderSample& out) override {
    if (fail) return HalStatus::io_error;
    out = sample;
    return HalStatus::ok;
  }
};
struct FakeIo final : DigitalIo {
  DigitalOutputs out{0xFF, 0xFF};  // anything but safe, so a missing write shows
  DigitalInputs in{};
  HalStatus write_outputs(const DigitalOutputs& o) override {
    out = o;
    return HalStatus::ok;
  }
  HalStatus read_inputs(DigitalInputs& i) override {
    i = in;
    return HalStatus::ok;
  }
};

struct Robot {
  FakeAnalog analog;
  FakeEncoders encoders;
  FakeIo io;
  DeadlineWatchdog watchdog{30'000};
  Kuka361Drives drives{analog, encoders, io, watchdog};
  TimeUs t = 0;
  JointVec cmd = JointVec::Constant(0.2);

  DriveStatus cycle(bool kick = true) {
    if (kick) watchdog.kick(t);
    JointVec q;
    drives.read_joints(t, q);
    const DriveStatus s = drives.step(t, cmd);
    t += 10'000;
    return s;
  }
  void expect_safe() const {
    for (double v : analog.last) EXPECT_EQ(v, 0.0);
    EXPECT_EQ(io.out.drive_enable_mask, 0);
    EXPECT_EQ(io.out.brake_release_mask, 0);
  }
  void enable() {
    watchdog.kick(t);
    ASSERT_TRUE(drives.request_enable(t));
    for (int i = 0; i < 40 && drives.state() != DriveState::enabled; ++i) cycle();
    ASSERT_EQ(drives.state(), DriveState::enabled);
  }
};

// The zero-velocity reference of every axis: its drive offset, not 0 V (facts: kuka361.md).
void expect_zero_velocity_reference(const AnalogVolts& volts) {
  for (std::size_t k = 0; k < kAxes; ++k) {
    EXPECT_NEAR(volts[k], volts_from_velocity(k, 0.0), 1e-15) << "axis " << k;
  }
}

TEST(Kuka361Drives, EnableSequenceHoldsZeroVelocityUntilTheBrakesAreOpen) {
  Robot r;
  r.watchdog.kick(0);
  ASSERT_TRUE(r.drives.request_enable(0));
  std::vector<DriveState> states;
  for (int i = 0; i < 35; ++i) {
    const DriveStatus s = r.cycle();
    states.push_back(s.state);
    if (s.state != DriveState::enabled) expect_zero_velocity_reference(s.volts);
    if (s.state == DriveState::enabling) {
      EXPECT_EQ(s.outputs.drive_enable_mask, kAllAxes);
      EXPECT_EQ(s.outputs.brake_release_mask, 0);  // drive holds before the brake opens
    }
  }
  // 100 ms enabling, 200 ms releasing, then enabled: cycles at 0, 10, ... ms.
  EXPECT_EQ(states[0], DriveState::enabling);
  EXPECT_EQ(states[9], DriveState::enabling);
  EXPECT_EQ(states[10], DriveState::releasing);
  EXPECT_EQ(states[29], DriveState::releasing);
  EXPECT_EQ(states[30], DriveState::enabled);
  EXPECT_NEAR(r.analog.last[0], volts_from_velocity(0, 0.2), 1e-15);
  EXPECT_EQ(r.io.out.brake_release_mask, kAllAxes);
}

TEST(Kuka361Drives, ControlledStopBrakesBeforeDisabling) {
  Robot r;
  r.enable();
  r.drives.request_disable(r.t);
  std::vector<DriveState> states;
  for (int i = 0; i < 60; ++i) {
    const DriveStatus s = r.cycle();
    states.push_back(s.state);
    if (s.state == DriveState::disabled) {
      for (double v : s.volts) EXPECT_EQ(v, 0.0);  // unpowered: the safe 0 V
    } else {
      expect_zero_velocity_reference(s.volts);  // powered: no drift while stopping and braking
    }
    if (s.state == DriveState::braking) {
      EXPECT_EQ(s.outputs.drive_enable_mask, kAllAxes);
      EXPECT_EQ(s.outputs.brake_release_mask, 0);
    }
  }
  EXPECT_EQ(states[0], DriveState::stopping);
  EXPECT_EQ(states[30], DriveState::braking);
  EXPECT_EQ(states[50], DriveState::disabled);
  r.expect_safe();
  EXPECT_EQ(r.drives.latched_reason(), StopReason::none);
}

TEST(Kuka361Drives, WatchdogExpiryStopsAtOnce) {
  Robot r;
  r.enable();
  r.cycle(false);
  r.cycle(false);
  r.cycle(false);  // 30 ms since the last kick: still alive
  EXPECT_EQ(r.drives.state(), DriveState::enabled);
  const DriveStatus s = r.cycle(false);  // 40 ms > 30 ms timeout
  EXPECT_EQ(s.state, DriveState::tripped);
  EXPECT_EQ(s.reason, StopReason::watchdog_expired);
  r.expect_safe();
  // Stays tripped while the watchdog is dead; clears once it is kicked again.
  EXPECT_FALSE(r.drives.clear_fault(r.t));
  EXPECT_FALSE(r.drives.request_enable(r.t));
  r.watchdog.kick(r.t);
  EXPECT_TRUE(r.drives.clear_fault(r.t));
  EXPECT_EQ(r.drives.state(), DriveState::disabled);
}

TEST(Kuka361Drives, EmergencyStopWinsAndIsLatchedFirst) {
  Robot r;
  r.enable();
  r.io.in.emergency_stop = true;
  const DriveStatus s = r.cycle(false);  // watchdog is fine at this point: e-stop is first
  EXPECT_EQ(s.reason, StopReason::emergency_stop);
  r.expect_safe();
  for (int i = 0; i < 5; ++i) r.cycle(false);  // the watchdog now expires too
  EXPECT_EQ(r.drives.latched_reason(), StopReason::emergency_stop);
  r.watchdog.kick(r.t);
  EXPECT_FALSE(r.drives.clear_fault(r.t));  // e-stop still open
  r.io.in.emergency_stop = false;
  EXPECT_TRUE(r.drives.clear_fault(r.t));
}

TEST(Kuka361Drives, FaultsTrip) {
  {
    Robot r;
    r.enable();
    r.io.in.drive_fault_mask = 0b000100;
    EXPECT_EQ(r.cycle().reason, StopReason::drive_fault);
    r.expect_safe();
  }
  {
    Robot r;
    r.enable();
    r.cmd(4) = std::numeric_limits<double>::infinity();
    EXPECT_EQ(r.cycle().reason, StopReason::command_invalid);
    r.expect_safe();
  }
  {
    Robot r;
    r.enable();
    r.encoders.fail = true;
    r.cycle();
    EXPECT_EQ(r.drives.latched_reason(), StopReason::encoder_error);
    r.expect_safe();
  }
  {
    Robot r;
    r.enable();
    r.analog.fail = true;
    r.cycle();
    EXPECT_EQ(r.drives.latched_reason(), StopReason::output_error);
    EXPECT_EQ(r.io.out.drive_enable_mask, 0);
    EXPECT_EQ(r.io.out.brake_release_mask, 0);
  }
}

TEST(Kuka361Drives, JointLimitsBlockThenTrip) {
  Robot r;
  r.enable();
  // Joint 2 at its upper limit (1.2 rad): pushing further is zeroed, moving back is allowed.
  // (Ranges: those of robot::kuka361_default_limits(), docs/kinematics.md.)
  r.encoders.sample.ticks[1] = ticks_from_joint(1, 1.2001);
  r.cmd = JointVec::Zero();
  r.cmd(1) = 0.3;
  DriveStatus s = r.cycle();
  EXPECT_EQ(s.state, DriveState::enabled);
  EXPECT_EQ(s.limit_blocked, 0b10);
  EXPECT_NEAR(s.volts[1], volts_from_velocity(1, 0.0), 1e-15);
  r.cmd(1) = -0.3;
  s = r.cycle();
  EXPECT_EQ(s.limit_blocked, 0);
  EXPECT_NEAR(s.volts[1], volts_from_velocity(1, -0.3), 1e-15);
  // Beyond the limit plus its margin: trip.
  r.encoders.sample.ticks[1] = ticks_from_joint(1, 1.2 + kLimitMarginRad + 0.01);
  r.cycle();  // reads the joint
  EXPECT_EQ(r.drives.latched_reason(), StopReason::joint_limit);
  r.expect_safe();
}

TEST(Kuka361Drives, StepAllocatesNothing) {
  Robot r;
  r.enable();
  DriveStatus s;
  EXPECT_NO_ALLOCATION(s = r.cycle());
  EXPECT_EQ(s.state, DriveState::enabled);
}

TEST(Kuka361Drives, NamesForEveryStateAndReason) {
  for (int i = 0; i <= static_cast<int>(DriveState::tripped); ++i) {
    EXPECT_STRNE(to_string(static_cast<DriveState>(i)), "unknown_drive_state");
  }
  for (int i = 0; i <= static_cast<int>(StopReason::command_invalid); ++i) {
    EXPECT_STRNE(to_string(static_cast<StopReason>(i)), "unknown_stop_reason");
  }
}

}  // namespace
