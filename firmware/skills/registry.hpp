#pragma once
// The skills compiled into this firmware, as the partitions' skill registry sees them
// (partitions/skill_hooks.hpp picks this header up with __has_include), and the skills'
// parameters.
//
// Layering: the hook adapters (hooks.cpp) are the one place where skills/ sees the partitions'
// interface types (SkillHooks, contexts, VisionResult); they use those types only, never a
// partitions function, so visforce_skills does not link against visforce_partitions. This
// header forward-declares what it names so that it compiles alone.

#include <cstdint>

#include "skills/alignment.hpp"
#include "skills/contour_following.hpp"
#include "skills/corner.hpp"
#include "skills/edge_features.hpp"
#include "skills/guarded_approach.hpp"

namespace visforce::partitions {
struct SkillHooks;
enum class SkillId : std::uint8_t;
}  // namespace visforce::partitions

namespace visforce::skills {

/// The hooks of a skill, or null when this firmware does not have it.
const partitions::SkillHooks* find_skill(partitions::SkillId id);

/// Parameters of the skills that the firmware configuration (partitions::FirmwareConfig) does
/// not carry: gains and thresholds of the skill layer. Defaults are the book's (docs/skills.md);
/// a scenario's firmware section may set them before the partitions start (skill_parameters()).
/// The adaptive cruise speed's parameters (docs/skills.md, "Adaptive cruise speed").
struct CruiseParameters {
  double station_mm = 4.0;        ///< preview station spacing (path/speed_preview.hpp)
  double kappa_window_mm = 10.0;  ///< arc length of each station's κ
  double speed_share = 0.85;      ///< of each joint's speed limit for the feed
  double accel_share = 0.5;       ///< of each joint's acceleration limit for the tangential acceleration
  /// The force error the curves may cause, as a share of |F^d| (the rest: noise, transients).
  double force_share = 0.1;
  /// ρ: the feedforward's residual relative to v·κ, measured (docs/skills.md).
  double feedforward_residual = 0.07;
  double max_accel = 2000.0;      ///< mm/s²
  /// The force governor's bound on |F_y − F^d| as a share of |F^d| (CornerPlannerConfig::cruise_force_bound).
  double force_bound_share = 1.0 / 3.0;
};

struct SkillParameters {
  // contour following (chapter 6)
  ContourControlConfig contour_control{};  ///< K_vs of (6.4), ω clamp, ω2 on/off
  int curvature_m = 9;                     ///< m of (6.19)
  vision::CurvatureConfig curvature{};
  bool compliance_in_feedforward = true;   ///< (6.21)
  /// camera_positioning without a contour in view: the optical axis is moved as if the contour
  /// were seen this far along the camera x axis, towards the edge (mm).
  double search_step_mm = 4.0;
  double max_log_x_cam_mm = 5.0;
  /// The feedforward's curvature (6.19) over this arc length (mm) instead of a fixed m entries
  /// (m then bounds the count, at least 5); 0: the book's fixed m.
  double curvature_window_mm = 0.0;
  // adaptive cruise speed (beyond the book: `x: velocity V adaptive`, skills/cruise_speed.hpp)
  CruiseParameters cruise{};
  // corners (chapter 7)
  CornerPlannerConfig corner{};
  CornerVisionConfig corner_vision{};
  // 3D alignment (chapter 5)
  AlignmentConfig alignment{};
  // guarded approach (§8.3)
  GuardedApproachConfig guarded{};  ///< the cap (v_vs_max); K and F^d come from the program
  // edge following (§8.4)
  EdgeFeatureConfig edge{};
};

/// The parameters in effect (static storage). Set them before the partitions start; the hooks
/// read them at subtask entry.
SkillParameters& skill_parameters();

/// Skill event codes (SkillControlOutput::events).
enum SkillEventCode : std::uint16_t {
  kEventCornerDetected = 1,  ///< value: the corner angle (rad)
  kEventCornerRefined = 2,   ///< value: shift of the offset corner (mm)
  kEventCornerState = 3,     ///< value: the new CornerState
  kEventAlignmentStep = 4,   ///< value: the new AlignmentStep
  kEventAlignmentDone = 5,
  kEventVisionCapped = 6,    ///< guarded approach: value 1 when the vision part is at its cap
};
const char* skill_event_name(std::uint16_t code);

}  // namespace visforce::skills
