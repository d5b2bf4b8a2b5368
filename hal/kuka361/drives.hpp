#pragma once
// Drive sequencing of the KUKA361: enable, brakes and the safe stop.
//
// Enabling (request_enable): references at 0 V, drives enabled with the brakes still applied;
// after enable_settle the brakes are released; after brake_release the joint-velocity commands
// pass through. Disabling (request_disable): 0 V; after stop_settle the brakes are applied; after
// brake_engage the drives are disabled. The waits are conservative choices (docs/hal.md): the
// drive's velocity loop must hold the axis before a brake opens, and the brake must be closed
// before the drive lets go.
//
// Stopping (trip): on watchdog expiry, emergency stop, a drive fault, a joint beyond its range,
// an encoder or output error or a non-finite command, everything happens in the same call: 0 V on
// every reference, drives disabled, brakes applied, and the first reason latched until
// clear_fault() finds the cause gone.
//
// Joint limits: a command that pushes a joint further beyond its range is zeroed for that joint
// (the joint may still move back); a joint more than kLimitMarginRad beyond its range trips.

#include <cstdint>

#include "core/types.hpp"
#include "kuka361/scaling.hpp"
#include "visforce/hal/analog_out.hpp"
#include "visforce/hal/digital_io.hpp"
#include "visforce/hal/encoder_in.hpp"
#include "visforce/hal/watchdog.hpp"

namespace visforce::hal::kuka361 {

constexpr double kLimitMarginRad = 0.05;
constexpr std::uint8_t kAllAxes = 0x3F;

enum class DriveState : std::uint8_t {
  disabled = 0,   ///< 0 V, drives off, brakes applied
  enabling,       ///< 0 V, drives on, brakes applied (waiting enable_settle)
  releasing,      ///< 0 V, drives on, brakes released (waiting brake_release)
  enabled,        ///< commands pass through
  stopping,       ///< 0 V, drives on, brakes released (waiting stop_settle)
  braking,        ///< 0 V, drives on, brakes applied (waiting brake_engage)
  tripped,        ///< 0 V, drives off, brakes applied, reason latched
};

enum class StopReason : std::uint8_t {
  none = 0,
  watchdog_expired,
  emergency_stop,
  drive_fault,
  joint_limit,
  encoder_error,
  output_error,
  command_invalid,
};

const char* to_string(DriveState s);
const char* to_string(StopReason r);

struct DriveTiming {
  TimeUs enable_settle_us = 100'000;
  TimeUs brake_release_us = 200'000;
  TimeUs stop_settle_us = 300'000;
  TimeUs brake_engage_us = 200'000;
};

struct DriveConfig {
  DriveTiming timing{};
  JointSigns signs = kOrocosHardwareSigns;  ///< hardware → controller joints (see scaling.hpp)
  double velocity_limit_rad_s = kVelocityLimitRadS;
  bool check_joint_limits = true;
};

struct DriveStatus {
  DriveState state = DriveState::disabled;
  StopReason reason = StopReason::none;   ///< latched reason while tripped
  AnalogVolts volts{};                    ///< references written this step
  DigitalOutputs outputs{};               ///< relays written this step
  std::uint8_t velocity_limited = 0;
  std::uint8_t voltage_clamped = 0;
  std::uint8_t limit_blocked = 0;         ///< joints whose command was zeroed at their range
};

class Kuka361Drives {
 public:
  Kuka361Drives(AnalogOut& analog, EncoderIn& encoders, DigitalIo& io, Watchdog& watchdog, const DriveConfig& config = {});

  /// Reads the encoders: model joint angles (rad). Trips on an encoder error.
  HalStatus read_joints(TimeUs now, JointVec& q);
  /// Starts the enable sequence (refused while tripped or the watchdog has expired).
  bool request_enable(TimeUs now);
  /// Starts the controlled stop (enabled or enabling → disabled).
  void request_disable(TimeUs now);
  /// Once per control cycle with the commanded model joint velocities (rad/s): checks the stop
  /// conditions, sequences the relays and writes the outputs.
  DriveStatus step(TimeUs now, const JointVec& qd_rad_s);
  /// Stops now: 0 V, drives off, brakes on; latches `reason` (the first one stays).
  void trip(StopReason reason, TimeUs now);
  /// Leaves `tripped` when the emergency stop is released and the watchdog is alive again.
  bool clear_fault(TimeUs now);

  DriveState state() const { return state_; }
  StopReason latched_reason() const { return reason_; }
  const JointVec& joints() const { return q_; }

 private:
  void enter(DriveState s, TimeUs now) {
    state_ = s;
    since_ = now;
  }
  void write_safe();

  AnalogOut& analog_;
  EncoderIn& encoders_;
  DigitalIo& io_;
  Watchdog& watchdog_;
  DriveConfig config_;
  DriveState state_ = DriveState::disabled;
  StopReason reason_ = StopReason::none;
  TimeUs since_ = 0;
  JointVec q_ = JointVec::Zero();
  bool have_joints_ = false;
};

}  // namespace visforce::hal::kuka361
