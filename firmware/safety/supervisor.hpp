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
#include "safety/limits.hpp"
#include "safety/trip.hpp"
#include "schunk/driver.hpp"
#include "visforce/hal/can_port.hpp"
#include "visforce/hal/hal_status.hpp"

namespace visforce::safety {

/// Vision result of the cycle as the control partition sees it.
struct VisionInput {
  bool have = false;   ///< a result exists (its features may still be invalid)
  TimeUs age_us = 0;   ///< now − exposure time of its image
  /// now − exposure time of the last image in which vision measured its feature (this
  /// subtask; from the subtask's start if none yet); −1: not known
  TimeUs measured_age_us = -1;
};

/// Everything one check reads: measurements, the cycle's commands and the HAL's statuses.
struct SafetyInputs {
  TimeUs now_us = 0;
  std::uint64_t cycle = 0;
  hal::schunk::FtSample ft{};          ///< SchunkDriver::latest(now)
  Wrench W_tf = Wrench::Zero();        ///< processed contact wrench in tf (N, N·mm)
  /// The same before the control loop's low-pass filter (bias and gravity compensated): the
  /// force and torque limits judge this one too, since the filter delays a rising force.
  Wrench W_tf_unfiltered = Wrench::Zero();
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
