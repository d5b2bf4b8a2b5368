#pragma once
// The safety supervisor of the control partition: once per control cycle, after the controller
// has computed its commands and before anything reaches the drives, it checks the cycle's inputs
// and commands against limits and reports the first trip with its reason and the values that
// caused it. A trip is latched: every later check reports it again, until reset() finds the
// cause gone. The response (zero twist this cycle, then the drives tripped: 0 V, drives off,
// brakes on) is what stop_command() (stop.hpp) tells the partition to do.
//
// Two kinds of limits:
//   - the supervisor's own (SupervisorConfig): joint ranges and velocities, F/T sample age, the
//     hard force/torque ceilings below the sensor's range, which nothing can raise;
//   - the task's (TaskLimits, set per subtask or skill): contact force and torque (clamped by
//     the ceilings), task-frame speeds, and what to do with stale vision and lost contact.
//
// Vision that is older than the task's limit is never used: the verdict says so, and whether
// the skill holds, slows down (speed_scale) or stops (a vision_stale trip).
//
// Pure and deterministic: the time comes in with the inputs; no allocation.

#include <cstdint>

#include "core/types.hpp"
#include "robot/kuka361.hpp"
#include "safety/trip.hpp"
#include "schunk/driver.hpp"
#include "visforce/hal/can_port.hpp"
#include "visforce/hal/hal_status.hpp"

namespace visforce::safety {

/// Hard ceilings, below the SCHUNK FT 450/45's range of ±450 N and ±45 N·m on every axis: a raw
/// sensor-frame component beyond them trips `sensor_overload` whatever the task says, and no
/// task limit can be set above them.
inline constexpr double kForceCeilingN = 400.0;
inline constexpr double kTorqueCeilingNmm = 40'000.0;

/// What a skill does while its vision result is too old to use.
enum class VisionStaleAction : std::uint8_t {
  hold,       ///< speed_scale 0: the task stands still (force control continues)
  slow_down,  ///< speed_scale = VisionPolicy::slow_scale
  stop,       ///< trip vision_stale
};

const char* to_string(VisionStaleAction a);

struct VisionPolicy {
  bool required = false;         ///< the subtask uses vision
  TimeUs max_age_us = 200'000;   ///< older results are not used (the controller's feature limit)
  VisionStaleAction action = VisionStaleAction::hold;
  double slow_scale = 0.25;      ///< speed factor for slow_down, in (0, 1]
  TimeUs stop_age_us = 2'000'000;  ///< hold/slow_down that lasts this long trips too (0: never)
};

struct ContactPolicy {
  bool required = false;            ///< the subtask must keep contact (e.g. contour following)
  double min_force_n = 2.0;         ///< |F_tf| below this is no contact
  TimeUs lost_after_us = 200'000;   ///< no contact for longer than this trips contact_lost
};

/// Limits of the current task (subtask or skill). Force and torque are clamped by the ceilings.
struct TaskLimits {
  double max_force_n = 150.0;          ///< |F| of W_tf (N)
  double max_torque_nmm = 15'000.0;    ///< |M| of W_tf (N·mm)
  double max_linear_speed_mm_s = 100.0;  ///< |v| of V_tf_cmd
  double max_angular_speed_rad_s = 0.5;  ///< |ω| of V_tf_cmd
  VisionPolicy vision{};
  ContactPolicy contact{};
};

struct SupervisorConfig {
  robot::JointLimits joints = robot::kuka361_default_limits();
  /// A joint this far beyond its range trips; inside the margin it trips only when the command
  /// drives it further out. Below hal/kuka361's kLimitMarginRad = 0.05 rad, so the supervisor's
  /// controlled stop comes before the drive layer's own.
  double joint_margin_rad = 0.02;
  /// Measured joint velocities may exceed qdot_max by this factor (encoder differentiation).
  double measured_velocity_factor = 1.25;
  /// The F/T sample is read once per 10 ms cycle and is about one cycle old; 25 ms rides through
  /// one lost reply (≈ 20 ms) and trips on the second in a row.
  TimeUs max_ft_age_us = 25'000;
  double force_ceiling_n = kForceCeilingN;       ///< may be lowered, never raised
  double torque_ceiling_nmm = kTorqueCeilingNmm; ///< may be lowered, never raised
  double linear_speed_ceiling_mm_s = 250.0;      ///< task speed limits are clamped to these
  double angular_speed_ceiling_rad_s = 1.0;
};

/// Vision result of the cycle as the control partition sees it.
struct VisionInput {
  bool have = false;   ///< a result exists (its features may still be invalid)
  TimeUs age_us = 0;   ///< now − exposure time of its image
};

/// Everything one check reads: measurements, the cycle's commands and the HAL's statuses.
struct SafetyInputs {
  TimeUs now_us = 0;
  std::uint64_t cycle = 0;
  hal::schunk::FtSample ft{};          ///< SchunkDriver::latest(now)
  Wrench W_tf = Wrench::Zero();        ///< processed contact wrench in tf (N, N·mm)
  JointVec q = JointVec::Zero();       ///< measured joint angles (rad)
  JointVec qdot = JointVec::Zero();    ///< measured joint velocities (rad/s)
  Twist V_tf_cmd = Twist::Zero();      ///< commanded task-frame twist (mm/s, rad/s)
  JointVec qdot_cmd = JointVec::Zero();  ///< commanded joint velocities (rad/s)
  VisionInput vision{};
  hal::CanBusState can_state = hal::CanBusState::error_active;
  hal::HalStatus encoder_status = hal::HalStatus::ok;  ///< of this cycle's encoder read
  hal::HalStatus analog_status = hal::HalStatus::ok;   ///< of the last analogue write
  bool watchdog_expired = false;
  bool drives_tripped = false;   ///< Kuka361Drives::state() == tripped (own reason latched there)
  bool timing_safe_stop = false; ///< rt::DegradationPolicy::level() == safe_stop
};

/// What to do with the vision result this cycle.
enum class VisionUse : std::uint8_t {
  not_required = 0,  ///< the task does not use vision
  use,               ///< fresh enough: use it
  hold,              ///< too old: do not use it; the task stands still
  slow_down,         ///< too old: do not use it; run at speed_scale
  stop,              ///< too old and the skill says stop (the verdict is a trip)
};

const char* to_string(VisionUse v);

struct SafetyVerdict {
  bool tripped = false;      ///< latched trip: stop (see stop_command)
  bool new_trip = false;     ///< the trip happened in this cycle (log it)
  TripRecord trip{};         ///< the latched trip (reason none when not tripped)
  VisionUse vision = VisionUse::not_required;
  double speed_scale = 1.0;  ///< factor on the task's speed set-points (vision policy)
  bool in_contact = false;   ///< |F_tf| >= the contact policy's min_force_n
};

/// Result of a reset request.
struct ResetResult {
  bool ok = false;
  TripRecord blocking{};  ///< when refused: the condition that still holds
};

struct SupervisorStats {
  std::uint32_t checks = 0;
  std::uint32_t trips = 0;
  std::uint32_t resets = 0;
  std::uint32_t refused_resets = 0;
  std::uint32_t vision_not_used = 0;  ///< cycles whose vision result was too old
  std::uint32_t by_reason[kTripReasonCount] = {};
};

class SafetySupervisor {
 public:
  explicit SafetySupervisor(const SupervisorConfig& config = {});

  /// The current task's limits, clamped to the ceilings (force, torque) and made sane (a
  /// non-positive or NaN limit becomes 0, which trips on any non-zero value). Restarts the
  /// contact timer at `now`.
  void set_task_limits(const TaskLimits& limits, TimeUs now);
  const TaskLimits& task_limits() const { return task_; }
  const SupervisorConfig& config() const { return config_; }

  /// What the task's vision policy says about a result of this age, before the controller runs
  /// (the partition feeds vision features to the controller only for VisionUse::use). check()
  /// comes to the same answer, and adds the stop_age_us timer of hold and slow_down.
  VisionUse judge_vision(const VisionInput& v) const;
  /// Speed factor of a vision verdict: 1 (use, not_required), slow_scale, or 0 (hold, stop).
  double speed_scale(VisionUse v) const;

  /// One control cycle. Trips within this call (the verdict of this cycle says stop).
  SafetyVerdict check(const SafetyInputs& in);

  bool tripped() const { return trip_.reason != TripReason::none; }
  const TripRecord& trip() const { return trip_; }

  /// Clears the latch when no trip condition holds in `in` (the contact timer restarts; the
  /// timing policy and the drives must have been reset before). Refused otherwise, naming the
  /// condition that still holds.
  ResetResult reset(const SafetyInputs& in);

  const SupervisorStats& stats() const { return stats_; }

 private:
  /// The first trip condition of `in` given the contact and stale-vision timers (reason none
  /// when there is none).
  TripRecord evaluate(const SafetyInputs& in, TimeUs last_contact_us, TimeUs stale_since_us,
                      VisionUse vision) const;
  bool contact(const Wrench& W_tf) const;

  SupervisorConfig config_;
  TaskLimits task_{};
  TripRecord trip_{};
  TimeUs last_contact_us_ = 0;  ///< last cycle with contact, or when the contact timer restarted
  TimeUs vision_stale_since_us_ = 0;
  bool vision_stale_ = false;
  SupervisorStats stats_{};
};

}  // namespace visforce::safety
