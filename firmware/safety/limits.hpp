#pragma once
// The limits the safety supervisor (supervisor.hpp) checks against, as plain data without HAL
// types, so that the firmware configuration (partitions/firmware_config.hpp) and the skills can
// hold and set them:
//   SupervisorConfig  the supervisor's own limits (joints, F/T sample age, hard ceilings);
//   TaskLimits        the current task's: contact force and torque, task-frame speed, and what
//                     to do with stale vision (VisionPolicy) and lost contact (ContactPolicy).

#include <cstdint>

#include "core/types.hpp"
#include "robot/kuka361.hpp"

namespace visforce::safety {

/// Hard ceilings, below the SCHUNK FT 450/45's range of ±450 N and ±45 N·m on every axis: a raw
/// sensor-frame component beyond them trips `sensor_overload` whatever the task says, and no
/// task limit can be set above them.
inline constexpr double kForceCeilingN = 400.0;
inline constexpr double kTorqueCeilingNmm = 40'000.0;
inline constexpr double kLinearSpeedCeilingMmS = 250.0;  ///< task speed limits are clamped to it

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
  /// Results that measured nothing (a black image, the contour out of view) count as old as
  /// the last one that did: for skills that cannot go on blind (contour following). Off for
  /// searches, which wait for a feature to appear, and for the corner planner, which takes the
  /// corner without contour data by design.
  bool measurement_required = false;
  /// Set by the control partition where the subtask's until or abort clause reads a vision
  /// feature and no timeout is programmed: the program waits on something only vision can see.
  bool end_condition_reads_vision = false;
  /// Such a subtask trips vision_stale when vision has measured nothing for this long (0:
  /// never): a camera that cannot see the feature any more (covered, blinded, the feature lost
  /// in a search) must not leave the robot waiting for ever. 5 s = 125 frames at 25 Hz, 2.5× the
  /// hold-to-stop time of stop_age_us, so a hold that recovers is not cut short.
  TimeUs end_condition_blind_us = 5'000'000;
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
  /// |ω| of V_tf_cmd: contour following turns the task frame at κ·v plus its feedback, up to
  /// about 2.7 rad/s on the sine contour at 75 mm/s in the emulator, hence 4.
  double max_angular_speed_rad_s = 4.0;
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
  /// The F/T sample is read once per 10 ms cycle and is about one cycle old. 60 ms rides through
  /// up to five lost replies in a row and trips on the sixth: a bus losing 5 % of its frames
  /// (about 14 % of the three-frame exchanges) then completes a 550 mm contour (issue 10), while
  /// the force loop (K = 4 /s: a 250 ms time constant) never runs on a reading older than a
  /// quarter of its time constant.
  TimeUs max_ft_age_us = 60'000;
  double force_ceiling_n = kForceCeilingN;       ///< may be lowered, never raised
  double torque_ceiling_nmm = kTorqueCeilingNmm; ///< may be lowered, never raised
  double linear_speed_ceiling_mm_s = kLinearSpeedCeilingMmS;  ///< task speed limits are clamped to these
  double angular_speed_ceiling_rad_s = 6.0;
};

}  // namespace visforce::safety
