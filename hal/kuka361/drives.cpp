#include "kuka361/drives.hpp"

#include <cmath>

namespace visforce::hal::kuka361 {

const char* to_string(DriveState s) {
  switch (s) {
    case DriveState::disabled: return "disabled";
    case DriveState::enabling: return "enabling";
    case DriveState::releasing: return "releasing";
    case DriveState::enabled: return "enabled";
    case DriveState::stopping: return "stopping";
    case DriveState::braking: return "braking";
    case DriveState::tripped: return "tripped";
  }
  return "unknown_drive_state";
}

const char* to_string(StopReason r) {
  switch (r) {
    case StopReason::none: return "none";
    case StopReason::watchdog_expired: return "watchdog_expired";
    case StopReason::emergency_stop: return "emergency_stop";
    case StopReason::drive_fault: return "drive_fault";
    case StopReason::joint_limit: return "joint_limit";
    case StopReason::encoder_error: return "encoder_error";
    case StopReason::output_error: return "output_error";
    case StopReason::command_invalid: return "command_invalid";
  }
  return "unknown_stop_reason";
}

Kuka361Drives::Kuka361Drives(AnalogOut& analog, EncoderIn& encoders, DigitalIo& io, Watchdog& watchdog,
                             const DriveConfig& config)
    : analog_(analog), encoders_(encoders), io_(io), watchdog_(watchdog), config_(config) {}

void Kuka361Drives::write_safe() {
  analog_.write(AnalogVolts{});
  io_.write_outputs(DigitalOutputs{0, 0});
}

void Kuka361Drives::trip(StopReason reason, TimeUs now) {
  write_safe();
  if (reason_ == StopReason::none) reason_ = reason;
  enter(DriveState::tripped, now);
}

bool Kuka361Drives::clear_fault(TimeUs now) {
  if (state_ != DriveState::tripped) return state_ == DriveState::disabled;
  DigitalInputs in;
  if (io_.read_inputs(in) != HalStatus::ok || in.emergency_stop || in.drive_fault_mask != 0u) return false;
  if (watchdog_.expired(now)) return false;
  reason_ = StopReason::none;
  enter(DriveState::disabled, now);
  return true;
}

HalStatus Kuka361Drives::read_joints(TimeUs now, JointVec& q) {
  EncoderSample s;
  const HalStatus st = encoders_.read(s);
  if (st != HalStatus::ok) {
    if (state_ != DriveState::disabled) trip(StopReason::encoder_error, now);
    return st;
  }
  q_ = joints_from_ticks(s, config_.signs);
  have_joints_ = true;
  q = q_;
  return HalStatus::ok;
}

bool Kuka361Drives::request_enable(TimeUs now) {
  if (state_ == DriveState::tripped || watchdog_.expired(now)) return false;
  if (state_ == DriveState::disabled || state_ == DriveState::stopping || state_ == DriveState::braking) {
    enter(DriveState::enabling, now);
  }
  return true;
}

void Kuka361Drives::request_disable(TimeUs now) {
  switch (state_) {
    case DriveState::enabled:
    case DriveState::releasing: enter(DriveState::stopping, now); break;
    case DriveState::enabling: enter(DriveState::braking, now); break;  // brakes were never released
    default: break;
  }
}

DriveStatus Kuka361Drives::step(TimeUs now, const JointVec& qd_rad_s) {
  DriveStatus out;
  // Stop conditions first: nothing below may move the robot once one of them holds.
  DigitalInputs in;
  const bool powered = state_ != DriveState::disabled && state_ != DriveState::tripped;
  if (io_.read_inputs(in) != HalStatus::ok) {
    if (powered) trip(StopReason::output_error, now);
  } else if (in.emergency_stop) {
    if (state_ != DriveState::tripped) trip(StopReason::emergency_stop, now);
  } else if (powered && in.drive_fault_mask != 0u) {
    trip(StopReason::drive_fault, now);
  }
  if (state_ != DriveState::disabled && state_ != DriveState::tripped && watchdog_.expired(now)) {
    trip(StopReason::watchdog_expired, now);
  }
  if (state_ == DriveState::enabled && !qd_rad_s.allFinite()) trip(StopReason::command_invalid, now);
  if (state_ == DriveState::enabled && config_.check_joint_limits && have_joints_) {
    for (std::size_t i = 0; i < kAxes; ++i) {
      const double q = q_(static_cast<int>(i));
      const AxisParameters& p = kAxesParameters[i];
      if (q < p.q_min_rad - kLimitMarginRad || q > p.q_max_rad + kLimitMarginRad) trip(StopReason::joint_limit, now);
    }
  }

  // Sequencing.
  const DriveTiming& t = config_.timing;
  const TimeUs in_state = now - since_;
  switch (state_) {
    case DriveState::enabling:
      if (in_state >= t.enable_settle_us) enter(DriveState::releasing, now);
      break;
    case DriveState::releasing:
      if (in_state >= t.brake_release_us) enter(DriveState::enabled, now);
      break;
    case DriveState::stopping:
      if (in_state >= t.stop_settle_us) enter(DriveState::braking, now);
      break;
    case DriveState::braking:
      if (in_state >= t.brake_engage_us) enter(DriveState::disabled, now);
      break;
    default: break;
  }

  DigitalOutputs relays{0, 0};
  switch (state_) {
    case DriveState::enabling:
    case DriveState::braking: relays = {kAllAxes, 0}; break;
    case DriveState::releasing:
    case DriveState::enabled:
    case DriveState::stopping: relays = {kAllAxes, kAllAxes}; break;
    case DriveState::disabled:
    case DriveState::tripped: break;
  }

  // Powered but not yet (or no longer) following commands: hold the zero-velocity reference.
  // For these drives 0 V is not zero velocity (the offsets V_off of scaling.hpp), so writing
  // 0 V while the brakes are open would let the arm drift.
  AnalogVolts volts{};
  if (state_ == DriveState::enabling || state_ == DriveState::releasing || state_ == DriveState::stopping ||
      state_ == DriveState::braking) {
    volts = drive_command(JointVec::Zero(), config_.velocity_limit_rad_s, config_.signs).volts;
  }
  if (state_ == DriveState::enabled) {
    JointVec qd = qd_rad_s;
    if (config_.check_joint_limits && have_joints_) {
      for (std::size_t i = 0; i < kAxes; ++i) {
        const int k = static_cast<int>(i);
        const AxisParameters& p = kAxesParameters[i];
        if ((q_(k) >= p.q_max_rad && qd(k) > 0.0) || (q_(k) <= p.q_min_rad && qd(k) < 0.0)) {
          qd(k) = 0.0;
          out.limit_blocked |= static_cast<std::uint8_t>(1u << i);
        }
      }
    }
    const DriveCommand c = drive_command(qd, config_.velocity_limit_rad_s, config_.signs);
    volts = c.volts;
    out.velocity_limited = c.velocity_limited;
    out.voltage_clamped = c.voltage_clamped;
  }

  if (state_ != DriveState::tripped) {
    if (analog_.write(volts) != HalStatus::ok || io_.write_outputs(relays) != HalStatus::ok) {
      trip(StopReason::output_error, now);
      volts = AnalogVolts{};
      relays = {0, 0};
    }
  } else {
    write_safe();  // keep asserting the safe outputs while tripped
  }
  out.state = state_;
  out.reason = reason_;
  out.volts = volts;
  out.outputs = relays;
  return out;
}

}  // namespace visforce::hal::kuka361
