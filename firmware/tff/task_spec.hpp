#pragma once
// Task specification in the task frame formalism (§3.1, §4.4, §4.5): for each of the six task
// frame directions a control type with its set-point and parameters, the task frame's relation
// to the end effector (§4.3), the until-condition that ends the subtask, and optional abort
// and timeout clauses. A Program is an ordered list of subtasks (traded control, §4.5.1).
//
// Everything is fixed-size; capacities are the constants below. Specs compare with == (source
// positions excluded) and print in normalised form (print.hpp), which parses back to an equal
// spec.

#include <cstddef>
#include <cstdint>

#include "tff/axis.hpp"

namespace visforce::tff {

// ---- capacities (compile-time; see docs/task-language.md) ----
inline constexpr int kMaxSubtasks = 32;     ///< subtasks in one program (all blocks of a file)
inline constexpr int kMaxTasks = 16;        ///< top-level TASK/SUBTASK blocks in one file
inline constexpr int kMaxComparisons = 12;  ///< comparisons in one until/abort clause
inline constexpr int kMaxTitleBytes = 80;   ///< UTF-8 bytes of a block title
inline constexpr int kMaxSkillBytes = 31;   ///< bytes of a skill identifier

// ---- defaults for what the book's programs leave implicit ----
inline constexpr double kDefaultForceGain = 4.0;       ///< K^f (1/s): §3.3.2, at most 4/s
inline constexpr double kDefaultVisionGain = 3.0;      ///< K^vs (1/s): §3.3.1, good 2..5/s
inline constexpr double kDefaultTrackingGain = 2.0;    ///< K^tr (1/s): not given by the book
inline constexpr double kDefaultAxialCompliance = 0.09;   ///< mm/N (force probe of §6.5.1)
inline constexpr double kDefaultPolarCompliance = 2.5e-7; ///< rad/(N·mm): 0.09 mm/N at 600 mm
inline constexpr double kDefaultTrackingMinSpeed = 5.0;   ///< mm/s: below, eq. 3.12 is not used
inline constexpr double kDefaultTrackingMinForce = 2.0;   ///< N: below, eqs. 3.11/4.6 not used

template <std::size_t N>
struct FixedString {
  char data[N + 1] = {};
  std::uint8_t size = 0;

  /// Copies up to N bytes; returns false (and copies nothing) when `count` > N.
  bool assign(const char* text, std::size_t count) {
    if (count > N) return false;
    for (std::size_t i = 0; i <= N; ++i) data[i] = i < count ? text[i] : '\0';
    size = static_cast<std::uint8_t>(count);
    return true;
  }
  const char* c_str() const { return data; }
  bool empty() const { return size == 0; }
  bool operator==(const FixedString&) const = default;
};
static_assert(kMaxTitleBytes <= 255 && kMaxSkillBytes <= 255, "FixedString sizes are uint8");

using Title = FixedString<kMaxTitleBytes>;
using SkillName = FixedString<kMaxSkillBytes>;

/// Position in the source text: 1-based line and column (columns count Unicode code points).
struct SourcePos {
  std::uint32_t line = 0;
  std::uint32_t column = 0;
};

// ---- directions ----

enum class ControlType : std::uint8_t { velocity, force, vision, tracking };
const char* to_string(ControlType t);

enum class VisionFeature : std::uint8_t {
  distance,  ///< axial directions: feature distance (mm)
  angle,     ///< polar directions: feature angle (rad)
};

enum class TrackingSource : std::uint8_t {
  forces,      ///< polar: Δθ from the contact force direction, eq. 3.11
  velocities,  ///< polar: Δθ from the commanded velocities, eq. 3.12
  moment,      ///< axial: Δ from a moment over a force, eq. 4.6
};
const char* to_string(TrackingSource s);

/// Force (or moment) control term, Table 3.1: K · k_inv · (F^m − F^d).
struct ForceTerm {
  double setpoint = 0.0;    ///< F^d (N) or M^d (N·mm)
  double gain = 0.0;        ///< K^f (1/s)
  double compliance = 0.0;  ///< k_inv (mm/N or rad/(N·mm))
  bool operator==(const ForceTerm&) const = default;
};

/// Vision control term, Table 3.1: K · (feature^d − feature^m).
struct VisionTerm {
  VisionFeature feature = VisionFeature::distance;
  bool in_camera_frame = false;  ///< the program said "in camera frame"
  double setpoint = 0.0;         ///< mm or rad
  double gain = 0.0;             ///< K^vs (1/s)
  bool operator==(const VisionTerm&) const = default;
};

/// Tracking term, Table 3.1 and eq. 6.7: K · Δ, with Δ identified per `source`.
struct TrackingTerm {
  TrackingSource source = TrackingSource::velocities;
  double gain = 0.0;                                  ///< K^tr (1/s)
  double min_speed = kDefaultTrackingMinSpeed;        ///< eq. 3.12: |v_tangent| needed (mm/s)
  double min_force = kDefaultTrackingMinForce;        ///< eqs. 3.11, 4.6: |F_normal| needed (N)
  /// Resolved by validate(): the force-controlled axial axis normal to the contact, and the
  /// remaining axial axis (the tangent for polar tracking, the moment axis for eq. 4.6).
  Axis normal = Axis::x;
  Axis tangent = Axis::x;
  bool operator==(const TrackingTerm&) const = default;
};

/// One task frame direction. `type` selects the primary law; a force direction may also carry
/// a vision term (shared control a1/p1 of §4.4); any direction may add the feedforward
/// input (a2/p2, a3/p3, vision with feedforward, velocity with
/// feedforward).
struct DirectionSpec {
  ControlType type = ControlType::velocity;
  bool shared_vision = false;
  bool feedforward = false;
  double velocity = 0.0;  ///< velocity directions: set-point (mm/s or rad/s)
  /// `adaptive` (beyond the book): the set-point is a cruise speed the skill lowers ahead of
  /// what the robot cannot follow at it (docs/skills.md, skills/cruise_speed.hpp).
  bool adaptive = false;
  ForceTerm force;
  VisionTerm vision;
  TrackingTerm tracking;
  bool operator==(const DirectionSpec&) const = default;
};

/// Shared-control form of a direction (§4.4), for printing and logging.
enum class DirectionForm : std::uint8_t {
  plain,                 ///< a single control type, no feedforward
  force_vision,          ///< a1 / p1: d^(f+vs)
  force_feedforward,     ///< a2 / p2: d^(f+ff)
  tracking_feedforward,  ///< a3 / p3: d^(tr+ff)
  vision_feedforward,    ///< d^(vs+ff): not shared control
  velocity_feedforward,  ///< d^(v+ff)
  force_vision_feedforward,  ///< a1/p1 with feedforward added
};
DirectionForm form_of(const DirectionSpec& d);
/// "a1", "p2", "vs+ff", ... or "" for plain directions.
const char* form_label(DirectionForm f, Axis a);

// Builders with the documented defaults (the parser uses the same).
DirectionSpec velocity_direction(double setpoint);
DirectionSpec force_direction(Axis a, double setpoint, double gain = kDefaultForceGain,
                              double compliance = 0.0 /* 0: default for the axis */);
DirectionSpec vision_direction(Axis a, double setpoint, bool in_camera_frame = false,
                               double gain = kDefaultVisionGain);
DirectionSpec tracking_direction(TrackingSource source, double gain = kDefaultTrackingGain);
/// Adds a vision term to a force direction (a1/p1).
DirectionSpec with_vision(DirectionSpec d, Axis a, double setpoint, bool in_camera_frame = false,
                          double gain = kDefaultVisionGain);
DirectionSpec with_feedforward(DirectionSpec d);
double default_compliance(Axis a);

// ---- until / abort conditions ----

enum class Subject : std::uint8_t {
  force,              ///< measured force (N) or moment (N·mm) along/about an axis
  feature_distance,   ///< vision feature of an axial direction (mm)
  feature_angle,      ///< vision feature of a polar direction (rad)
  relative_distance,  ///< path length travelled in this subtask (mm)
  elapsed_time,       ///< time spent in this subtask (s)
};
const char* to_string(Subject s);

enum class Comparator : std::uint8_t { greater, less, greater_equal, less_equal };
const char* to_string(Comparator c);  ///< ">", "<", ">=", "<="

enum class Connective : std::uint8_t { first, and_, or_ };

/// One comparison "subject op value". `and` binds tighter than `or`.
struct Comparison {
  Connective connective = Connective::first;  ///< how it joins the previous comparison
  Subject subject = Subject::elapsed_time;
  Axis axis = Axis::x;  ///< force and feature subjects
  bool in_camera_frame = false;
  Comparator op = Comparator::greater;
  double value = 0.0;  ///< in the subject's unit (N, N·mm, mm, rad, mm, s)
  SourcePos pos;       ///< where the comparison starts in the source (not compared by ==)
  bool operator==(const Comparison& o) const;
};

struct Condition {
  std::uint8_t count = 0;
  Comparison items[kMaxComparisons] = {};
  bool empty() const { return count == 0; }
  bool operator==(const Condition& o) const;
};

// ---- subtasks and programs ----

enum class TaskFrameRelation : std::uint8_t {
  fixed,                    ///< task frame fixed to the end effector
  variable,                 ///< task frame may rotate w.r.t. the end effector
  variable_visual_servoing, ///< variable, with the camera positioned by visual servoing (§6.4.1)
};
const char* to_string(TaskFrameRelation r);  ///< "fixed", "variable", "variable - visual servoing"

enum class BlockKind : std::uint8_t { task, subtask };

struct SubtaskSpec {
  BlockKind kind = BlockKind::subtask;
  Title title;
  std::uint8_t task_index = 0;  ///< the top-level block (Program::tasks) it belongs to
  TaskFrameRelation relation = TaskFrameRelation::fixed;
  SkillName skill;  ///< optional: the skill layer that adds its own terms ("" = none)
  DirectionSpec dir[kAxisCount] = {};
  Condition until;
  Condition abort_if;
  double timeout_s = 0.0;  ///< 0: no timeout
  SourcePos pos;           ///< header position (not compared by ==)
  SourcePos dir_pos[kAxisCount] = {};  ///< direction lines (line 0: not given; not compared)

  const DirectionSpec& direction(Axis a) const { return dir[index(a)]; }
  DirectionSpec& direction(Axis a) { return dir[index(a)]; }
  bool operator==(const SubtaskSpec& o) const;
};

/// A top-level block of a file: a TASK or SUBTASK with directions (one subtask), or a TASK
/// whose body is a list of SUBTASK blocks (`grouped`).
struct TaskBlock {
  BlockKind kind = BlockKind::task;
  bool grouped = false;
  Title title;
  std::uint8_t first = 0;  ///< first subtask index
  std::uint8_t count = 0;  ///< number of subtasks
  bool operator==(const TaskBlock&) const = default;
};

struct Program {
  std::uint8_t subtask_count = 0;
  std::uint8_t task_count = 0;
  SubtaskSpec subtasks[kMaxSubtasks] = {};
  TaskBlock tasks[kMaxTasks] = {};
  bool operator==(const Program& o) const;
};

// ---- validation ----

enum class SpecError : std::uint8_t {
  ok = 0,
  not_finite,                ///< a number is NaN or infinite
  gain_not_positive,         ///< K must be > 0
  compliance_not_positive,   ///< k_inv must be > 0
  limit_not_positive,        ///< tracking minimum speed/force and timeout must be > 0
  feature_axis_mismatch,     ///< feature distance on a polar axis or angle on an axial one
  tracking_axis_mismatch,    ///< forces/velocities need a polar axis, moment an axial one
  tracking_needs_force,      ///< no force direction normal to the tracking direction
  tracking_ambiguous_force,  ///< both candidate normal directions are force directions
  shared_needs_force,        ///< a vision term was added to a non-force direction
  condition_axis_mismatch,   ///< feature distance/angle condition on the wrong kind of axis
};
const char* to_string(SpecError e);

struct SpecCheck {
  SpecError error = SpecError::ok;
  Axis axis = Axis::x;    ///< the direction at fault (when the error concerns one)
  int comparison = -1;    ///< the comparison at fault (condition errors), -1 otherwise
  bool in_abort = false;  ///< the comparison is in the abort clause
  bool ok() const { return error == SpecError::ok; }
};

/// Checks a subtask and resolves the tracking axes (TrackingTerm::normal/tangent). The
/// parser calls it; programmatic specs should too.
SpecCheck validate(SubtaskSpec& s);

}  // namespace visforce::tff
