#pragma once
// The narrow interface through which a skill (firmware/skills/) adds to the two partition steps
// (docs/architecture.md, "Partitions and skills"). A subtask runs GENERICALLY when it names no
// skill: the hybrid controller executes its spec, the vision partition measures contour
// features for its vision directions. A skill adds what the generic path cannot express:
//
//   control step, before the hybrid controller (control_prepare):
//     read the cycle's context; write feedforward inputs and features into tff::TaskInputs;
//     scale set-points (corner slow-down).
//   control step, after the hybrid controller (control_finish):
//     add twist terms; command the end effector's rotation about the tool axis separately from
//     the task frame's (visual servoing of the camera, (6.3)); replace the task-frame/end-
//     effector relation; report events; fail.
//   vision step (vision_process):
//     run its own processing on the grabbed image with the control state at the exposure time
//     and fill the VisionResult (features, feedforward, curvature, matched entry, corner state,
//     path entry, payload).
//
// Dispatch is static: SkillId (messages.hpp) indexes a SkillRegistry of SkillHooks (a fixed
// table of function pointers, each optional). The skills layer provides the table through
// `skills/registry.hpp` (see builtin_skills() below); tests build their own registries.
//
// State: each hook gets the `void*` state its entry carries (control_state for the control
// hooks, vision_state for the vision hooks). The two run in different partitions, possibly on
// different threads or cores: they must not share writable state; the VisionResult (and its
// payload) is the only way from the vision side to the control side. The state objects are
// the skill's own static storage; the *_enter hooks reset them at subtask entry.
//
// All hooks run inside a partition step: no allocation, no waiting, bounded time.

#include <cstdint>

#include "core/frames.hpp"
#include "core/types.hpp"
#include "partitions/firmware_config.hpp"
#include "partitions/messages.hpp"
#include "rt/latest_mailbox.hpp"
#include "tff/hybrid_controller.hpp"
#include "tff/task_spec.hpp"
#include "vision/image.hpp"

namespace visforce::partitions {

/// What a control hook may read: the cycle as the control partition sees it.
struct ControlContext {
  TimeUs now_us = 0;
  double dt_s = 0.01;                           ///< time since the previous control cycle
  const FirmwareConfig* config = nullptr;
  const tff::SubtaskSpec* spec = nullptr;       ///< the active subtask, as programmed
  std::uint8_t subtask = 0;
  bool entered = false;                         ///< first cycle of this subtask
  double subtask_time_s = 0.0;
  double relative_distance_mm = 0.0;
  JointVec q = JointVec::Zero();
  Pose T_abs_ee = Pose::Identity();             ///< FK(q)
  const Mat6* J_ee = nullptr;                   ///< the Jacobian at q, [v_ee; ω] = J_ee·q̇ (robot/kuka361.hpp)
  Pose T_ee_tf = Pose::Identity();              ///< the relation at the start of this cycle
  Pose T_abs_tf = Pose::Identity();             ///< T_abs_ee · T_ee_tf, (6.15)
  Wrench W_tf = Wrench::Zero();                 ///< filtered contact wrench in tf
  Wrench W_tf_raw = Wrench::Zero();             ///< unfiltered
  Twist V_tf_cmd_prev = Twist::Zero();          ///< what was commanded in the previous cycle
  /// The latest vision result and how its fetch went (null before the first one). Use it only
  /// when vision_info.usable(); its age is vision_info.age (from the image's exposure).
  const VisionResult* vision = nullptr;
  rt::ReadInfo vision_info{};
};

/// An event a skill reports (logged; code meanings are the skill's, see SkillHooks::event_name).
struct SkillEvent {
  std::uint16_t code = 0;
  double value = 0.0;
};

/// What the control hooks contribute. The partition resets it every cycle.
struct SkillControlOutput {
  /// control_prepare: factor on each direction's set-point (velocity, force or feature
  /// set-point) for this cycle, e.g. the corner slow-down on x.
  Vec6 setpoint_scale = Vec6::Ones();
  /// control_finish: added to the hybrid controller's twist (tf).
  Twist V_tf_add = Twist::Zero();
  /// control_finish, variable relations: the end effector turns about the tool axis (the task
  /// frame's z axis) at ee_omega_z (rad/s), (6.3), while the task frame's orientation keeps
  /// integrating its own commanded θz rate; the relation T_ee_tf absorbs the difference
  /// (§6.4.1 footnote 3). Without it the end effector does not turn about that axis.
  bool ee_rotation = false;
  double ee_omega_z = 0.0;
  /// control_finish: replace the task-frame/end-effector relation before this cycle's twist
  /// is mapped to the joints (e.g. re-seating the task frame on a measured contour).
  bool set_relation = false;
  Pose T_ee_tf = Pose::Identity();
  /// Events of this cycle (at most kMaxSkillEvents; more are dropped).
  SkillEvent events[kMaxSkillEvents] = {};
  std::uint8_t event_count = 0;
  /// The skill cannot go on: the partition stops the robot (StopReason::skill_failed) and
  /// reports `fail_reason` (a static string).
  bool fail = false;
  const char* fail_reason = nullptr;

  /// Appends an event; false when the cycle's list is full.
  bool add_event(std::uint16_t code, double value) {
    if (event_count >= kMaxSkillEvents) return false;
    events[event_count].code = code;
    events[event_count].value = value;
    ++event_count;
    return true;
  }
};

/// What the vision hook may read: the image and the control state at its exposure.
struct VisionContext {
  TimeUs now_us = 0;
  const FirmwareConfig* config = nullptr;
  const tff::SubtaskSpec* spec = nullptr;  ///< the subtask the control partition runs now
  std::uint8_t subtask = 0;
  bool entered = false;                    ///< first image of this subtask
  /// The grabbed sub-image; its pixel (0, 0) is full-image pixel (window_u0, window_v0), so
  /// the calibrated principal point in it is (c_x − window_u0, c_y − window_v0).
  vision::ImageView image{};
  int window_u0 = 0;
  int window_v0 = 0;
  TimeUs exposure_us = 0;
  std::uint32_t frame_sequence = 0;
  bool pose_valid = false;
  PoseSample pose{};    ///< control state interpolated at the exposure time (when pose_valid)
  PoseSample latest{};  ///< the newest control state received
  Pose T_abs_cam = Pose::Identity();  ///< pose.T_abs_ee · T_ee_cam (when pose_valid)
};

struct SkillHooks {
  const char* name = nullptr;  ///< as written after `skill:` (to_string(SkillId))
  void* control_state = nullptr;
  void* vision_state = nullptr;

  /// Control partition, first cycle of a subtask that uses this skill (before prepare).
  void (*control_enter)(void* state, const ControlContext& ctx) = nullptr;
  /// Control partition, every cycle, before the hybrid controller.
  void (*control_prepare)(void* state, const ControlContext& ctx, tff::TaskInputs& inputs,
                          SkillControlOutput& out) = nullptr;
  /// Control partition, every cycle, after the hybrid controller.
  void (*control_finish)(void* state, const ControlContext& ctx,
                         const tff::ControllerOutput& controller, SkillControlOutput& out) = nullptr;
  /// Vision partition, first image of a subtask that uses this skill.
  void (*vision_enter)(void* state, const VisionContext& ctx) = nullptr;
  /// Vision partition, every image while the skill is active. The result arrives with the
  /// header filled (sequence, stamps, subtask, skill, mode = skill, status = ok) and everything
  /// else cleared; returning false marks it VisionStatus::skill_failed.
  bool (*vision_process)(void* state, const VisionContext& ctx, VisionResult& result) = nullptr;
  /// Readable name of an event code (for logs); may be null.
  const char* (*event_name)(std::uint16_t code) = nullptr;
  /// Control partition, at the entry of a subtask with this skill: the skill's own safety
  /// limits (e.g. contact required with a lost-contact time, what to do on stale vision).
  /// `limits` arrives with the configuration's limits of the subtask (SafetySettings); a
  /// per-subtask entry of the configuration still wins. May be null.
  void (*safety_limits)(const FirmwareConfig& config, const tff::SubtaskSpec& spec,
                        safety::TaskLimits& limits) = nullptr;
  /// The skill reads "nothing found" in an image as information (free space ahead, the feature
  /// not yet in view): an unexposed (black, white) image must not reach it. The vision
  /// partition publishes such an image as VisionStatus::unexposed instead of calling the hook,
  /// and vision then ages from the last exposed image. Skills that judge their images
  /// themselves (contour and corner following: no contour is no measurement) leave it false.
  bool needs_exposed_image = false;
};

/// A fixed table from SkillId to hooks. Entries are null until set; none and unknown are never
/// set.
class SkillRegistry {
 public:
  /// Sets (or clears, with nullptr) the hooks of `id`; false for none/unknown.
  bool set(SkillId id, const SkillHooks* hooks);
  const SkillHooks* find(SkillId id) const;
  /// Number of skills present.
  int size() const;

 private:
  const SkillHooks* hooks_[kSkillCount] = {};
};

/// The skills compiled into this firmware. When the skills layer provides `skills/registry.hpp`
/// it declares
///     namespace visforce::skills { const partitions::SkillHooks* find_skill(partitions::SkillId); }
/// and this registry holds what it returns for every id; without it the registry is empty and
/// every skill is "not available".
SkillRegistry builtin_skills();

/// `skill:` name → id (none for an empty name, unknown for anything not listed).
SkillId skill_from_name(const char* name);

/// The skill a subtask needs: its `skill:` name, or contour_following for the relation
/// `variable - visual servoing` (§6.4.1), or camera_positioning for a `variable` relation whose
/// until-condition reads a camera-frame feature (SUBTASK 1.8 of §4.5.1), or none.
SkillId skill_for(const tff::SubtaskSpec& s);

}  // namespace visforce::partitions
