#include "kuka361/scaling.hpp"

#include <cmath>

namespace visforce::hal::kuka361 {

double joint_from_ticks(std::size_t axis, std::int32_t ticks, const JointSigns& s) {
  const AxisParameters& p = kAxesParameters[axis];
  const double q_hw = static_cast<double>(static_cast<std::int64_t>(ticks) - p.encoder_offset) * rad_per_tick(axis);
  return s[axis] * q_hw;
}

std::int32_t ticks_from_joint(std::size_t axis, double q_rad, const JointSigns& s) {
  const AxisParameters& p = kAxesParameters[axis];
  const double q_hw = s[axis] * q_rad;
  return static_cast<std::int32_t>(std::llround(q_hw / rad_per_tick(axis)) + p.encoder_offset);
}

double volts_from_velocity(std::size_t axis, double qd_rad_s, const JointSigns& s) {
  const AxisParameters& p = kAxesParameters[axis];
  return p.volts_per_rad_s * (s[axis] * qd_rad_s) + p.drive_offset_v;
}

double velocity_from_volts(std::size_t axis, double volts, const JointSigns& s) {
  const AxisParameters& p = kAxesParameters[axis];
  return s[axis] * (volts - p.drive_offset_v) / p.volts_per_rad_s;
}

JointVec joints_from_ticks(const EncoderSample& sample, const JointSigns& s) {
  JointVec q;
  for (std::size_t i = 0; i < kAxes; ++i) q(static_cast<int>(i)) = joint_from_ticks(i, sample.ticks[i], s);
  return q;
}

DriveCommand drive_command(const JointVec& qd_rad_s, double velocity_limit_rad_s, const JointSigns& s) {
  DriveCommand c;
  for (std::size_t i = 0; i < kAxes; ++i) {
    double qd = qd_rad_s(static_cast<int>(i));
    if (!std::isfinite(qd)) {
      c.volts[i] = 0.0;
      c.velocity_limited |= static_cast<std::uint8_t>(1u << i);
      continue;
    }
    if (qd > velocity_limit_rad_s || qd < -velocity_limit_rad_s) {
      qd = qd > 0.0 ? velocity_limit_rad_s : -velocity_limit_rad_s;
      c.velocity_limited |= static_cast<std::uint8_t>(1u << i);
    }
    double v = volts_from_velocity(i, qd, s);
    if (v > kMaxVolts || v < -kMaxVolts) {
      v = v > 0.0 ? kMaxVolts : -kMaxVolts;
      c.voltage_clamped |= static_cast<std::uint8_t>(1u << i);
    }
    c.volts[i] = v;
  }
  return c;
}

}  // namespace visforce::hal::kuka361
