#pragma once
// The KUKA361's six joints with their analogue velocity servos (book §3.1.3, §3.3; docs/
// emulator.md, "Joint servos"). Input: commanded joint velocities (rad/s at the joint; the HAL
// model converts volts). Per joint: a pure delay, a first-order lag (the closed velocity loop),
// acceleration and velocity limits (current and voltage saturation of the drive), integration
// to the motor-side position (what the motor encoders measure), and an optional backlash dead
// band between motor and link (the link position is what moves the tool).
//
// Integrated at a fixed step (default 0.5 ms, 2 kHz) with the exact discretisation of the lag.
// Allocation-free after construction.

#include <array>

#include "core/types.hpp"

namespace visforce::emu {

struct JointServoParams {
  double step_s = 0.0005;           ///< integration step (s): 2 kHz
  double time_constant_s = 0.006;   ///< velocity-loop lag τ (s): ~26 Hz bandwidth
  double delay_s = 0.002;           ///< pure delay (s): D/A, drive electronics
  /// Velocity limit (rad/s): 1 rad/s, the limit used with this robot (facts/kuka361.md).
  JointVec velocity_limit = JointVec::Constant(1.0);
  /// Acceleration limit (rad/s²): main axes carry the arm, the wrist axes only the tool.
  JointVec acceleration_limit = (JointVec() << 3.0, 3.0, 3.0, 6.0, 6.0, 6.0).finished();
  /// Total backlash (dead band) between motor and link (rad); 0 = none.
  JointVec backlash = JointVec::Zero();
};

class JointServo {
 public:
  /// Capacity of the delay line: commands held at once (≥ delay / command period + 1).
  static constexpr int kDelayCapacity = 256;

  explicit JointServo(const JointServoParams& params = {}, const JointVec& q0 = JointVec::Zero());

  /// Sets the commanded joint velocity from now on (zero-order hold); it reaches the drives
  /// after the delay. Values beyond the velocity limit saturate in the drive.
  void command(const JointVec& qd_cmd);
  /// Integrates dt seconds (in fixed steps; a remainder is done as one shorter step).
  void advance(double dt_s);
  /// Resets positions to q0, velocities to zero, clears the delay line and sets time 0.
  void reset(const JointVec& q0);

  /// Link positions (rad): what moves the tool (forward kinematics of the actual pose).
  const JointVec& q() const { return q_link_; }
  /// Motor-side positions expressed at the joint (rad): what the motor encoders measure.
  const JointVec& q_motor() const { return q_motor_; }
  /// Motor velocities (rad/s at the joint).
  const JointVec& qd() const { return v_; }
  /// Link velocities over the last step (rad/s).
  const JointVec& qd_link() const { return v_link_; }
  /// The command currently acting on the drives (after the delay).
  const JointVec& acting_command() const { return u_; }
  double time_s() const { return t_; }
  const JointServoParams& params() const { return p_; }

 private:
  void step(double h);

  struct Entry {
    double t;
    JointVec v;
  };
  JointServoParams p_;
  JointVec q_motor_, q_link_, v_, v_link_, u_;
  double t_ = 0.0;
  std::array<Entry, kDelayCapacity> ring_{};
  int head_ = 0, count_ = 0;  // ring_[head_] is the oldest pending command
};

}  // namespace visforce::emu
