#pragma once
// The messages between the two partitions and out of them (docs/architecture.md, "Partitions
// and skills"):
//
//   control → vision   PoseSample, one per control cycle, in an SpscRing: the vision partition
//                      keeps a short history and interpolates the robot pose at an image's
//                      exposure time.
//   vision → control   VisionResult in a LatestMailbox, stamped with the image's EXPOSURE time,
//                      so that the control partition's fetch() reports the feature age and
//                      rejects stale results (ControllerSettings::max_feature_age_us).
//   out (telemetry)    ControlRecord and VisionRecord in SpscRings drained by a low-priority
//                      writer (the emulator's logs; on the board, a debug link); a full ring
//                      drops and counts, the partitions never wait. ControlStatus in a
//                      LatestMailbox for a supervisor.
//
// Everything is fixed-size and trivially copyable; capacities are the constants below.

#include <cstdint>

#include "core/frames.hpp"
#include "core/types.hpp"
#include "rt/latest_mailbox.hpp"
#include "rt/spsc_ring.hpp"
#include "rt/stage_monitor.hpp"
#include "safety/trip.hpp"
#include "tff/axis.hpp"
#include "tff/task_spec.hpp"

namespace visforce::partitions {

// ---- capacities ----
inline constexpr std::uint32_t kPoseRingCapacity = 32;      ///< 320 ms of control cycles
inline constexpr int kPoseHistory = 64;                     ///< samples the vision side keeps (640 ms)
inline constexpr std::uint32_t kControlLogCapacity = 128;   ///< 1.28 s of control records
inline constexpr std::uint32_t kVisionLogCapacity = 64;     ///< 2.56 s of vision records at 25 Hz
inline constexpr int kSkillPayloadBytes = 256;              ///< skill-defined part of a VisionResult
inline constexpr int kMaxSkillEvents = 4;                   ///< skill events per control cycle
inline constexpr std::uint32_t kEventLogCapacity = 64;      ///< timing and safety events (both partitions)

/// The skill layer's entries (firmware/skills), by the name a subtask gives in `skill:` or
/// implied by its relation (skill_hooks.hpp).
enum class SkillId : std::uint8_t {
  none = 0,            ///< generic execution by the hybrid controller
  contour_following,   ///< ch. 6: camera visual servoing (6.3)-(6.6), path log, feedforward (6.18)-(6.21)
  corner_following,    ///< ch. 7: corner detection (7.1)-(7.4), finite state control, (7.5)
  alignment,           ///< ch. 5: 3D alignment with a rectangle, circle or ellipse
  guarded_approach,    ///< §8.3: shared force + vision approach with the tool in view (ECL)
  edge_following,      ///< §8.4: following a door edge, fixed EOL, lateral camera
  camera_positioning,  ///< §8.2 subtask 1.8: camera over the contour, tool standing still
  unknown,             ///< a `skill:` name that is not one of the above
};
inline constexpr int kSkillCount = static_cast<int>(SkillId::unknown);  ///< none .. camera_positioning
const char* to_string(SkillId s);  ///< "contour_following", ... ("none", "unknown")

/// Life of the control partition.
enum class ControlPhase : std::uint8_t {
  starting = 0,  ///< F/T sensor start-up and drive enable sequence
  taring,        ///< collecting rest readings for the force bias
  running,       ///< executing the program
  finished,      ///< the program's last until-condition fired; drives stopped
  stopped,       ///< a safe stop: the program or a safety check ended it; drives stopped
  error,         ///< the program cannot run (missing skill, bad configuration); drives stopped
};
const char* to_string(ControlPhase p);

/// Why the partition left `running` (or never got there).
enum class StopReason : std::uint8_t {
  none = 0,
  program_finished,     ///< the last subtask's until-condition
  program_aborted,      ///< an `abort if` clause
  subtask_timeout,      ///< a subtask's `timeout`
  skill_missing,        ///< the subtask needs a skill this firmware does not have
  skill_unknown,        ///< `skill:` names no known skill
  skill_failed,         ///< the skill reported a failure (SkillControlOutput::fail)
  no_program,           ///< the configuration has no program (or an empty one)
  force_sensor_failed,  ///< the SCHUNK sensor did not start or stopped delivering samples (start-up, taring)
  drives_tripped,       ///< the drive layer stopped the robot before the program ran (start-up, taring)
  drives_not_enabled,   ///< the enable sequence did not finish in time
  safety_trip,          ///< the safety supervisor tripped while running: ControlPartition::trip() has the reason
};
const char* to_string(StopReason r);

/// How the vision partition processed an image.
enum class VisionMode : std::uint8_t {
  none = 0,  ///< nothing asked for vision: the image is released unprocessed
  contour,   ///< generic: ISEF scan → TLS tangent → (6.10)-(6.14), features per direction
  skill,     ///< the active skill's vision hook
};
const char* to_string(VisionMode m);

enum class VisionStatus : std::uint8_t {
  ok = 0,
  no_pose,         ///< no control state covers the exposure time
  scan_failed,     ///< the contour scan found no valid tangent (see ContourMeasurement::scan)
  bad_geometry,    ///< the contour chain rejected its inputs (depth, stiffness)
  skill_failed,    ///< the skill's vision hook reported a failure
  idle,            ///< VisionMode::none
  unexposed,       ///< a black or white image (vision/exposure_check.hpp): nothing measured
};
const char* to_string(VisionStatus s);

/// The control state of one cycle, for the vision partition (pose at exposure, §6.4.3).
struct PoseSample {
  TimeUs t_us = 0;
  JointVec q = JointVec::Zero();
  Pose T_abs_ee = Pose::Identity();  ///< FK(q), firmware model
  Pose T_ee_tf = Pose::Identity();   ///< the task frame relation this cycle
  Wrench W_tf = Wrench::Zero();      ///< filtered contact wrench in tf
  Twist V_tf_cmd = Twist::Zero();    ///< commanded task-frame twist
  std::uint8_t subtask = 0;
  SkillId skill = SkillId::none;
  ControlPhase phase = ControlPhase::starting;
  tff::TaskFrameRelation relation = tff::TaskFrameRelation::fixed;
  /// The control partition is degraded (consecutive overruns): the vision partition reduces
  /// its processing too (docs/timing.md, "Degradation").
  bool degraded = false;
};

/// One contour measurement in the image (generic contour mode; skills may fill it too).
struct ContourMeasurement {
  bool valid = false;
  std::uint8_t scan = 0;     ///< vision::ScanStatus of the scan
  std::uint8_t n_found = 0;  ///< scan lines that found the contour
  double x_p = 0.0;          ///< ^c x_p (pixels), (6.9)
  double theta = 0.0;        ///< ^c θ (rad), (6.9); = ^c_cam θ
  double x_cam = 0.0;        ///< ^c_cam x (mm), (6.10)
  double z_cam = 0.0;        ///< object plane depth used (mm)
};

/// One entry of the logged path (§6.4.5): the corrected offset contour ^abs_coc H of (6.14).
struct PathEntry {
  bool valid = false;
  std::uint32_t index = 0;  ///< 0, 1, ... per logged entry
  double x = 0.0;           ///< mm, abs
  double y = 0.0;
  double theta = 0.0;       ///< rad, tangent angle in abs (about abs z)
  double s = 0.0;           ///< arc length along the logged path (mm)
};

/// The result of one vision step.
struct VisionResult {
  std::uint32_t sequence = 0;        ///< 1, 2, ... per published result
  std::uint32_t frame_sequence = 0;  ///< the grabber's frame counter of the image
  TimeUs exposure_us = 0;            ///< when the image was exposed (the mailbox stamp)
  TimeUs completed_us = 0;           ///< when the result was published
  std::uint8_t subtask = 0;          ///< the subtask it was computed for
  SkillId skill = SkillId::none;
  VisionMode mode = VisionMode::none;
  VisionStatus status = VisionStatus::idle;
  /// Per task-frame direction, in the sense of tff::FeatureInput (the frame relative to the
  /// feature, Table 3.1): mm for x, y, z; rad for θx, θy, θz.
  double feature[tff::kAxisCount] = {};
  bool feature_valid[tff::kAxisCount] = {};
  /// Feedforward per direction (mm/s, rad/s); used by directions that say `with feedforward`.
  double feedforward[tff::kAxisCount] = {};
  bool feedforward_valid[tff::kAxisCount] = {};
  ContourMeasurement contour{};
  PathEntry path{};
  // Skill results worth logging (contour following, corners); NaN-free when not used.
  bool curvature_valid = false;
  double curvature = 0.0;          ///< κ of the contour at the matched entry (1/mm), (6.19)
  std::int32_t matched_index = -1; ///< path entry matched to the predicted tool pose, (6.17)
  std::uint8_t corner_state = 0;   ///< skill-defined state of the corner FSM (§7.3)
  Vec2 corner = Vec2::Zero();      ///< offset corner in abs (mm), (7.4)
  // Work done, for the emulator's execution-time model.
  std::uint16_t scan_lines = 0;
  std::uint32_t pixels = 0;
  // Anything else the skill wants to hand to its control side.
  std::uint16_t payload_size = 0;
  alignas(8) std::uint8_t payload[kSkillPayloadBytes] = {};
};

/// Telemetry of one control cycle.
struct ControlRecord {
  TimeUs t_us = 0;
  ControlPhase phase = ControlPhase::starting;
  StopReason reason = StopReason::none;
  std::uint8_t subtask = 0;
  SkillId skill = SkillId::none;
  JointVec q = JointVec::Zero();
  Vec6 abs_tf = Vec6::Zero();    ///< T_abs_tf as [x y z αx αy αz] (mm, rad), frames.hpp
  Vec6 abs_ee = Vec6::Zero();    ///< T_abs_ee likewise
  double tf_rel_angle = 0.0;     ///< rotation of T_ee_tf about its z axis since subtask entry (rad)
  Wrench W_tf_raw = Wrench::Zero();  ///< contact wrench in tf, compensated, unfiltered
  Wrench W_tf = Wrench::Zero();      ///< filtered
  Twist V_tf_cmd = Twist::Zero();    ///< commanded task-frame twist (controller + skill)
  Vec6 feedforward = Vec6::Zero();   ///< feedforward inputs used this cycle
  std::uint8_t feedforward_mask = 0; ///< bit i: feedforward[i] was valid and used
  std::uint8_t dir_type[tff::kAxisCount] = {};  ///< tff::ControlType of each direction
  std::uint8_t dir_form[tff::kAxisCount] = {};  ///< tff::DirectionForm of each direction
  std::uint8_t flags = 0;                       ///< OR of the controller's DirectionFlag bits
  double ee_omega_z = 0.0;           ///< skill's end-effector rotation about the tool axis (rad/s)
  double path_length_mm = 0.0;       ///< cumulative path of the tf origin
  double relative_distance_mm = 0.0; ///< path since the subtask started
  std::uint32_t vision_generation = 0;
  TimeUs vision_age_us = -1;         ///< age of the vision result used (-1: none usable)
  std::uint8_t vision_read = 0;      ///< rt::ReadStatus of this cycle's fetch
  std::uint8_t drive_state = 0;      ///< hal::kuka361::DriveState
  std::uint8_t force_status = 0;     ///< hal::schunk::SchunkStatus of the latest sample
  std::uint8_t solve_status = 0;     ///< robot::JointSolveStatus
  double joint_scale = 1.0;          ///< velocity-limit scale of the joint solve
  std::uint8_t event_count = 0;      ///< skill events this cycle
  std::uint16_t event_code[kMaxSkillEvents] = {};
  double event_value[kMaxSkillEvents] = {};
  // Safety and timing of this cycle.
  safety::TripReason trip = safety::TripReason::none;  ///< latched supervisor trip
  std::uint8_t vision_use = 0;       ///< safety::VisionUse of this cycle
  double speed_scale = 1.0;          ///< factor on the velocity set-points (vision policy x degradation)
  std::uint8_t timing_level = 0;     ///< rt::DegradationLevel after the previous cycle
  std::uint32_t exec_us = 0;         ///< execution time of this cycle up to its logging stage (µs)
};

/// Telemetry of one vision cycle: the result and the pose it used.
struct VisionRecord {
  VisionResult result{};
  bool pose_valid = false;
  Vec6 abs_cam = Vec6::Zero();  ///< camera pose at exposure (FK + hand-eye), [x y z αx αy αz]
  std::uint32_t exec_us = 0;    ///< execution time of the cycle up to its logging stage (µs)
};

/// What a partition reports besides its records: timing and safety events, for the log.
enum class EventKind : std::uint8_t {
  overrun = 0,   ///< a cycle over its cycle budget (duration, budget, stages over theirs)
  level_change,  ///< the degradation level changed (previous → level, consecutive overruns)
  safety_trip,   ///< the supervisor tripped (trip: reason, value, limit; describe() it)
  vision_stale,  ///< the control partition stopped using vision (hold / slow_down): value = VisionUse
  vision_fresh,  ///< vision usable again after vision_stale
  deadline_miss, ///< a cycle that ended more than a period after its release (response, period)
};
const char* to_string(EventKind k);

struct PartitionEvent {
  TimeUs t_us = 0;
  std::uint8_t partition = 0;        ///< hal::PartitionId: 0 control, 1 vision
  EventKind kind = EventKind::overrun;
  std::uint64_t cycle = 0;
  std::uint32_t duration_us = 0;     ///< overrun: the cycle's execution time; deadline_miss: its response
  std::uint32_t budget_us = 0;       ///< overrun: the cycle budget; deadline_miss: the period
  std::uint32_t stage_overruns = 0;  ///< overrun: bit i = stage i over its budget
  std::uint8_t worst_stage = 0;      ///< overrun: the stage furthest over its budget
  std::uint32_t worst_stage_us = 0;
  rt::DegradationLevel level = rt::DegradationLevel::nominal;     ///< after the event
  rt::DegradationLevel previous = rt::DegradationLevel::nominal;  ///< level_change
  std::uint16_t consecutive = 0;     ///< consecutive late cycles (overruns or deadline misses)
  std::uint8_t value = 0;            ///< vision_stale: safety::VisionUse
  safety::TripRecord trip{};         ///< safety_trip
};

/// The timing events of a completed cycle, into `out`: the lateness the policy judged (an
/// overrun of the cycle budget, or a deadline miss, as `judge` says) and a level change (when
/// `d.changed`). `worst_stage_us` is the time of `r.worst_stage` in this cycle. Returns how many
/// (0, 1 or 2).
int timing_events(std::uint8_t partition, TimeUs t_us, const rt::CycleReport& r, const rt::DegradationEvent& d,
                  rt::TimingJudge judge, std::uint32_t cycle_budget_us, std::uint32_t period_us,
                  std::uint32_t worst_stage_us, PartitionEvent (&out)[2]);

/// The supervisor's view of the control partition (latest value).
struct ControlStatus {
  ControlPhase phase = ControlPhase::starting;
  StopReason reason = StopReason::none;
  safety::TripReason trip = safety::TripReason::none;  ///< for safety_trip
  rt::DegradationLevel timing = rt::DegradationLevel::nominal;
  SkillId skill = SkillId::none;   ///< for skill_* reasons: which skill
  std::uint8_t subtask = 0;        ///< active (or last) subtask
  std::uint32_t steps = 0;
  double path_length_mm = 0.0;
};

/// The channels between the partitions and to the outside, owned by whoever builds the
/// partitions (static storage on the board).
struct Channels {
  rt::SpscRing<PoseSample, kPoseRingCapacity> poses;        ///< control → vision
  rt::LatestMailbox<VisionResult> vision;                    ///< vision → control
  rt::SpscRing<ControlRecord, kControlLogCapacity> control_log;
  rt::SpscRing<VisionRecord, kVisionLogCapacity> vision_log;
  rt::SpscRing<PartitionEvent, kEventLogCapacity> control_events;  ///< control's timing and safety events
  rt::SpscRing<PartitionEvent, kEventLogCapacity> vision_events;   ///< vision's timing events
  rt::LatestMailbox<ControlStatus> status;
};

}  // namespace visforce::partitions
