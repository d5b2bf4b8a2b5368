#pragma once
// Contour following at corners (chapter 7): the vision side watches the path ahead for a corner
// (§7.2: a failed normal scan, a clean re-scan turned by more than a threshold), places the
// offset corner (7.1)-(7.4) and refines it once the camera is back over the contour; the control
// side runs the finite-state planner of Fig. 7.5 (§7.3):
//
//      normal ──corner detected──▶ slow_down ──tool at offset corner──▶ corner
//        ▲  ▲                                                            │ turned by the
//        │  └──────────────── speed_up ◀───────────────────────────────-─┘ corner angle
//        │      v = v_normal        (v ramps up at a_speed_up)
//        └── look_ahead (beyond the book, §7.4): the top image lines see no edge while
//            v > v_centre_limit: v is capped at v_centre_limit until the corner is detected.
//
//  normal:    v = v_normal, feedforward from the path log (chapter 6).
//  slow_down: v falls to v_corner so that it is reached at the corner (a_slow_down); the
//             feedforward is 0 (a straight edge); contour data measured while the end effector
//             turns fast (|ω_vs| > fast_turn) is not logged.
//  corner:    v = v_corner, the arc feedforward (7.5) about the task z axis.
//  speed_up:  v ramps to v_normal; the log restarts with the edge after the corner.

#include <cstdint>

#include "core/status.hpp"
#include "path/matching.hpp"
#include "skills/contour_following.hpp"
#include "vision/corner_detector.hpp"

namespace visforce::skills {

// ---- image line <-> contour plane ----

/// A contour line seen in the image (image-plane pixels, θ from y_p counter-clockwise) as a line
/// in the contour plane (abs), corrected for the camera-setup compliance (6.14). The line's θ is
/// the angle of its normal (cos θ, sin θ) about abs z (vision::PlanarLine's convention).
Result<vision::PlanarLine> image_line_to_plane(const vision::PlanarLine& image_line, const ContourImageInput& in,
                                               const ContourVisionConfig& cfg);
/// The inverse, for predicting where a known plane line appears in the current image.
Result<vision::PlanarLine> plane_line_to_image(const vision::PlanarLine& plane_line, const ContourImageInput& in,
                                               const ContourVisionConfig& cfg);

// ---- vision side ----

struct CornerVisionConfig {
  vision::CornerConfig detector{};
  double refine_max_x_cam_mm = 1.5;  ///< camera "back over the contour" for the refinement (§7.2)
  /// Look-ahead on the top lines (beyond the book, §7.4): a scan band centred this many pixels
  /// above the image centre; negative disables it. It only slows the planner down when the
  /// normal speed is above CornerPlannerConfig::v_centre_limit.
  double look_ahead_rows = 56.0;
  /// The look-ahead scan runs only while the commanded speed is above this (mm/s), the only
  /// case the planner uses it in (the skill sets it to CornerPlannerConfig::v_centre_limit).
  double look_ahead_above_mm_s = 50.0;
  /// Scan the look-ahead lines at every speed (the adaptive cruise speed's preview needs them).
  bool look_ahead_always = false;
};

enum class CornerEventKind : std::uint8_t { none, detected, refined };

struct CornerEvent {
  CornerEventKind kind = CornerEventKind::none;
  Vec2 offset_corner = Vec2::Zero();  ///< (7.4) in the plane (mm): the tool line meets the contour after
  /// Where the tool's corner manoeuvre starts (mm): convex, the vertex (the tool's arc about it
  /// begins abeam it); concave, the tool path's own vertex (both walls offset by r_t meet).
  Vec2 start = Vec2::Zero();
  Vec2 vertex = Vec2::Zero();         ///< the contour's corner in the plane (mm)
  double turn = 0.0;                  ///< θ_z(2) − θ_z(1) (rad), + a left turn
  double theta_before = 0.0;          ///< tool-path line angle before (normal angle, rad)
};

struct CornerVisionResult {
  ContourVisionResult contour{};
  vision::CornerStatus corner_status = vision::CornerStatus::straight;
  CornerEvent event{};
  bool look_ahead_edge = true;  ///< the top lines see an edge (or the look-ahead is off)
  bool ahead_valid = false;     ///< the look-ahead lines measured the contour:
  Vec2 ahead_contour = Vec2::Zero();  ///< a point of it in the plane (abs, mm; not offset)
  bool contour_jumped = false;  ///< the scan's tangent turned by more than a corner: not used
};

/// The chapter-6 pipeline plus corner detection and refinement. One corner at a time, and a
/// second one queued when the camera, a lead ahead, has already passed it.
class CornerVision {
 public:
  ContourVisionConfig contour{};
  CornerVisionConfig corner{};

  void reset();
  /// One image. `ee_turning_fast` suppresses logging (§7.3); `corner_passed` tells that the
  /// tool has left the corner (the planner's speed_up), which restarts the log and re-arms the
  /// detector. No allocation.
  CornerVisionResult step(const vision::ImageView& image, const ContourImageInput& in, bool ee_turning_fast,
                          bool corner_passed);

  const ContourVision& pipeline() const { return vision_; }
  bool corner_pending() const { return pending_; }
  /// A corner is pending, or its edge has not been measured since: the skill knows where the
  /// contour goes without seeing it.
  bool corner_known() const { return pending_ || awaiting_; }

 private:
  void queue_second_corner(const vision::PlanarLine& seen, double side, double threshold);

  ContourVision vision_;
  bool pending_ = false;   ///< a corner was detected, the tool has not passed it
  bool awaiting_ = false;  ///< detected, and the camera has not yet measured the edge after it
  bool refined_ = false;
  bool restart_log_ = false;
  vision::PlanarLine after_line_{};  ///< the pending corner's contour after it (plane, not offset)
  bool queued_ = false;              ///< a second corner, seen past the pending one, waits
  CornerEvent queued_event_{};
  vision::PlanarLine queued_tool_line_{}, queued_after_line_{};
  bool have_line_ = false;
  vision::PlanarLine last_contour_{};  ///< the corrected contour (not offset), plane
  vision::PlanarLine tool_line_{};     ///< the corrected offset contour before the corner
  double kappa_recent_ = 0.0;          ///< curvature of the newest logged entries (1/mm)
  CornerEvent event_{};
};

// ---- control side: the planner of Fig. 7.5 ----

enum class CornerState : std::uint8_t { normal, look_ahead, slow_down, corner, speed_up, inside_turn };
const char* to_string(CornerState s);

struct CornerPlannerConfig {
  double v_normal = 50.0;        ///< mm/s (§7.4)
  double v_corner = 10.0;        ///< mm/s round the corner
  double v_centre_limit = 50.0;  ///< highest speed the centre lines alone see corners at (§7.4)
  double a_slow_down = 300.0;    ///< mm/s²
  double a_speed_up = 50.0;      ///< mm/s²
  double r_t = 12.5;             ///< tool radius (mm), (7.5)
  double k_tool = 13.2;          ///< tool stiffness (N/mm), §7.4, (7.5)
  double turn_done_tolerance = 0.03;  ///< rad: the corner is taken when the task frame turned this close
  double fast_turn = 0.5;        ///< rad/s: |ω_vs| above this is a fast end-effector turn (§7.3)
  double K_steer = 4.0;          ///< 1/s: turning the camera onto the edge after the corner
  /// Look-ahead: the cap stays this long (mm of travel) after the top lines last saw no edge.
  double look_ahead_hold_mm = 30.0;
  // Inside (concave) corners, beyond the book: arrive at the tool path's vertex at v_inside,
  // stop there and turn the task frame at inside_turn_rate. The second wall counts as reached
  // when it pushes back along the travel by more than inside_block_ratio × the normal force.
  double v_inside = 5.0;           ///< mm/s (the slowest speed tracking works at, (3.12))
  double inside_turn_rate = 1.0;   ///< rad/s
  double inside_block_ratio = 0.8;
  /// The task frame turns at v·|κ| on a curve of the tool path; the speed is capped so that
  /// this stays within the wrist (1 rad/s, kuka361_default_limits) less the visual servoing's
  /// own rotation on top: v ≤ curve_turn_rate / |κ_ahead|, never below v_corner.
  double curve_turn_rate = 0.8;  ///< rad/s
  bool adaptive_speed = true;     ///< both curvature caps on (off: constant speed, as the book's runs)
  /// Without the feedforward (before the tool reaches the path log) only the tracking loop (6.7)
  /// turns the task frame: at ω = v·κ it lags by e = ω/K^tr, and the force loop absorbs the
  /// normal speed v·e with ΔF = v·e/(K^f·k_inv). Keeping ΔF within half the set-point gives
  /// v ≤ √(feedback_curve_coeff/κ), feedback_curve_coeff = ½|F_d|·K^tr·K^f·k_inv (mm²/s²·mm,
  /// set from the subtask; 0: no such cap).
  double feedback_curve_coeff = 0.0;
  /// The subtask's speed is `adaptive`: v_normal is a cruise speed and the planned target of
  /// skills/cruise_speed.hpp (CornerPlannerInput::cruise_*) replaces both curvature caps above,
  /// at the tangential acceleration the joints allow.
  bool cruise = false;
  /// The cruise's force governor (beyond the book; as a machining feed-rate override holds the
  /// cutting force): the normal force's error |F_y − F^d| should stay within this bound (N; 0:
  /// off). Past half of it the speed no longer rises; past three quarters it falls, the faster
  /// the nearer the error is to the bound (the full deceleration at it): the error a task-frame
  /// lag e causes is v·e/(K^f·k_inv), so it shrinks with v.
  double cruise_force_bound = 0.0;
  /// mm/s²: the cruise speeds up at no more than this (it slows down at what the joints allow).
  double cruise_speed_up = 150.0;
};

/// Where the optical axis should be while the camera has no contour under it past a corner:
/// the point of the edge after the corner (the ray from `vertex` at angle `after_angle`) at
/// distance r_AB from the tool centre A, or the vertex itself while A is farther than r_AB
/// from it. (§7.3)
Vec2 corner_steering_target(const Vec2& A, double r_AB, const Vec2& vertex, double after_angle);

struct CornerPlannerInput {
  double dt_s = 0.01;
  path::PlanarPose tool{};      ///< actual tool centre and task frame angle (plane, abs)
  double task_z_up = -1.0;      ///< ẑ_t · ẑ_abs
  double F_y = 0.0;             ///< normal force (N)
  double F_x = 0.0;             ///< force along the travel (N; < 0 against it)
  double omega_vs = 0.0;        ///< the end effector's visual-servoing rate (rad/s)
  CornerEvent event{};          ///< from the vision side (kind none when nothing new)
  bool look_ahead_edge = true;
  double kappa_ahead = 0.0;     ///< largest |κ| of the tool path ahead (1/mm), from the path log
  bool feedforward = true;      ///< (6.20) is available (the tool is matched in the path log)
  bool cruise_valid = false;    ///< a cruise plan from a fresh preview (config.cruise)
  double cruise_target = 0.0;   ///< mm/s (skills/cruise_speed.hpp)
  double cruise_accel = 0.0;    ///< mm/s²
  double force_error = 0.0;     ///< F_y − F^d (N), for the cruise's force governor
};

struct CornerPlannerOutput {
  CornerState state = CornerState::normal;
  double v_x = 0.0;                 ///< tangential set-point (mm/s)
  bool override_feedforward = false;  ///< use `omega_ff` instead of the path log's
  double omega_ff = 0.0;            ///< about the task z axis (rad/s)
  bool log_contour = true;          ///< false while the end effector turns fast
  bool corner_passed = false;       ///< true once, when the corner state ends
  /// Inside turn: the tool stands in a wedge, where the walls' reactions add up to more than
  /// the push along y (the x direction holds still). The y set-point is eased to F_d²/|F|:
  /// in equilibrium |F| = F_d/√cos β (β between the resultant and y): 1.41·F_d at β = 60°
  /// instead of F_d/cos β = 2·F_d.
  bool hold_normal = false;
  double distance_to_corner = 0.0;  ///< along the tool's direction (mm), in slow_down
  double turned = 0.0;              ///< task frame rotation since the corner began (rad)
};

class CornerPlanner {
 public:
  CornerPlannerConfig config{};

  void reset();
  CornerPlannerOutput step(const CornerPlannerInput& in);
  CornerState state() const { return state_; }
  /// Starts from this speed instead of v_normal (an adaptive cruise entered while moving).
  void set_speed(double v) { v_ = v; }
  const CornerEvent& corner() const { return corner_; }

 private:
  void corner_arc(const CornerPlannerInput& in, CornerPlannerOutput& out);   // convex: (7.5)
  void inside_turn(const CornerPlannerInput& in, CornerPlannerOutput& out);  // concave
  double curve_limited(double v, double kappa_ahead, bool feedforward) const;  // the speed a curve ahead allows
  double cruise_limited(double v, const CornerPlannerInput& in) const;          // the same, planned

  CornerState state_ = CornerState::normal;
  double v_ = -1.0;  ///< current set-point (negative: not started)
  CornerEvent corner_{};
  CornerEvent next_{};      ///< a corner detected while this one is taken
  bool has_next_ = false;
  double theta_entry_ = 0.0;
  double blind_hold_ = 0.0;  ///< look-ahead hold left (mm)
  double theta_prev_ = 0.0;
  double turned_ = 0.0;
};

}  // namespace visforce::skills
