#pragma once
// Planar contour following with vision-based feedforward (chapter 6), in two halves that match
// the two partitions:
//
//  * ContourVision (vision partition, once per image): scan the contour (6.8)/(6.9), the contour
//    chain (6.10)-(6.14), log the corrected offset contour with its arc length, predict the
//    actual tool pose (6.15)-(6.17), match it in the log, fit the curvature over m entries
//    (6.19), correct it for the tool compliance (6.21) and give the feedforward (6.18)/(6.20).
//  * ContourControl (control partition, every cycle): the end-effector rotation ω1 + ω2 of
//    (6.3)-(6.6) that keeps the camera over the contour, combined with the hybrid controller's
//    task-frame twist ((6.1), (6.2), tracking (6.7) with the feedforward) into the physical twist
//    and the new task/end-effector relation.
//
// Conventions (docs/skills.md, path/feedforward.hpp): the task frame's x axis is the direction
// of travel, its y axis points away from the object (F_y > 0 in contact, F_y^d = +30 N); the
// plane is abs z = plane_z. The camera's contour frame x axis (the normal of (6.11)) points to
// the tool's side of the contour when `offset_sign` = +1 (the object on the image's −x side, the
// book's mounting).

#include <cstdint>

#include "core/frames.hpp"
#include "path/matching.hpp"
#include "path/path_log.hpp"
#include "skills/double_contact.hpp"
#include "vision/camera_model.hpp"
#include "vision/contour_scanner.hpp"
#include "vision/curvature.hpp"

namespace visforce::skills {

struct ContourVisionConfig {
  vision::CameraIntrinsics camera{};
  vision::ScanConfig scan{};
  double plane_z_abs = 0.0;  ///< height of the contour (the workpiece's top edge) in abs (mm)
  /// < 0: the contour's depth in the camera frame is this fixed value (mm), the book's way
  /// (the camera rides at a known height); otherwise it follows from plane_z_abs and the pose.
  double depth_mm = 0.0;
  double r_t = 12.5;         ///< tool radius (mm), (6.12)
  double offset_sign = 1.0;  ///< +1: the tool is on the contour frame's +x side (see file comment)
  double k_cam = 21.2;       ///< camera-setup stiffness (N/mm), (6.14)
  double k_inv_tool = 0.09;  ///< tool compliance (mm/N), (6.16), (6.21)
  int m = 9;                 ///< entries per curvature fit (6.19)
  /// > 0: the fit spans about this arc length (mm) instead: the odd number of entries at the
  /// log's spacing around the match, at least 5 and at most m. A fixed count stretches with the
  /// speed (9 entries at 150 mm/s span 48 mm and flatten the peaks).
  double curvature_window_mm = 0.0;
  double T_vs_s = 0.04;      ///< vision period (s), (6.17)
  vision::CurvatureConfig curvature{};
  bool compliance_in_feedforward = true;  ///< apply (6.21) (off: κ^ee = κ)
  double max_match_overshoot_mm = 1.0;
  /// Log only when the optical axis is this close to the contour (mm): the measurement is then
  /// free of lens distortion (§6.4.3, footnote 5) and in order along the path.
  double max_log_x_cam_mm = 5.0;
};

/// What the control partition needs from one image (the vision partition's output message).
struct ContourVisionResult {
  bool contour_valid = false;   ///< the scan found the contour
  vision::ScanStatus scan_status = vision::ScanStatus::invalid_config;
  double x_cam_mm = 0.0;        ///< ^c_cam x^m (6.10)
  double theta_cam = 0.0;       ///< ^c_cam θ^m (rad)
  double x_p = 0.0;             ///< ^c x_p (pixels)
  bool logged = false;          ///< an entry was appended to the path log
  path::AppendResult append = path::AppendResult::too_close;
  path::PathEntry entry{};      ///< the entry (when logged)
  bool matched = false;
  path::PathMatch match{};
  path::PlanarPose tool_actual{};     ///< (6.16)
  path::PlanarPose tool_predicted{};  ///< (6.17)
  bool feedforward_valid = false;
  double kappa = 0.0;           ///< 1/mm at the match, + left turn (6.19)
  double kappa_ee = 0.0;        ///< (6.21)
  /// Largest |κ| of the logged tool path from the match (the whole log while there is no match)
  /// to the newest entry: the curvature the tool meets before it reaches what the camera sees
  /// now (1/mm).
  double kappa_ahead = 0.0;
  double omega_ff = 0.0;        ///< about the task frame z (rad/s) (6.18)/(6.20)
  double depth_mm = 0.0;        ///< ^c_cam z of the plane
};

/// Inputs of one image, at its exposure time.
struct ContourImageInput {
  std::int64_t t_us = 0;
  Pose T_abs_ee = Pose::Identity();  ///< FK of q at the exposure
  Pose T_ee_cam = Pose::Identity();  ///< hand-eye calibration
  Pose T_ee_tf = Pose::Identity();   ///< task/end-effector relation at the exposure
  Vec2 F_abs = Vec2::Zero();         ///< planar contact force on the tool, abs axes (N)
  double F_y = 0.0;                  ///< normal force ^t F_y (N, > 0 in contact)
  double v_x = 0.0;                  ///< commanded tangential velocity ^t v_x^c (mm/s)
  bool log_contour = true;           ///< false while the end effector turns fast (§7.3)
};

class ContourVision {
 public:
  ContourVisionConfig config{};

  void reset() { log_.clear(); }
  /// One image. No allocation.
  ContourVisionResult step(const vision::ImageView& image, const ContourImageInput& in);

  /// The measurement half: scan and chain (no logging, no matching). Also used by the corner
  /// planner's re-scan logic. Fills contour_valid, x/θ, depth and `coc` (the corrected offset
  /// contour, planar) when valid.
  ContourVisionResult measure(const vision::ImageView& image, const ContourImageInput& in, path::PlanarPose& coc);
  /// The matching half: predicted tool pose, match, curvature, feedforward.
  void match_and_feedforward(const ContourImageInput& in, ContourVisionResult& out) const;

  /// The corrected offset contour of a contour line seen at (x_cam, θ_cam) (6.10)-(6.14) in the
  /// plane; also the corrected (not offset) contour with `offset` = false (§7.2).
  Result<path::PlanarPose> contour_in_plane(double x_p, double theta_cam, const ContourImageInput& in,
                                            bool offset) const;

  const path::PathLog& log() const { return log_; }
  path::PathLog& log() { return log_; }

 private:
  double largest_curvature(int from) const;
  int fit_entries(double match_index) const;  ///< m for (6.19) at the match (curvature_window_mm)

  path::PathLog log_;
};

struct ContourControlConfig {
  double K_vs = 3.0;          ///< 1/s: visual servoing of B, (6.4); §3.3: 2..5/s
  double plane_z_abs = 0.0;
  double depth_mm = 0.0;      ///< < 0: fixed depth of B in the camera frame (see ContourVisionConfig)
  bool use_omega2 = true;     ///< the tangent-based feedforward of B, (6.5)
  std::int64_t max_vision_age_us = 200'000;  ///< older vision: ω1 = ω2 = 0
  double max_omega_vs = 2.0;  ///< rad/s: clamp of ω1 + ω2 (the robot's wrist limit is higher)
};

/// The latest vision measurement as the control partition sees it.
struct ContourSighting {
  bool valid = false;
  double x_cam_mm = 0.0;
  double theta_cam = 0.0;
  std::int64_t age_us = 0;
};

struct ContourControlOutput {
  double omega1 = 0.0;  ///< about abs z (rad/s)
  double omega2 = 0.0;
  double omega_vs = 0.0;
  DoubleContactCommand command{};
};

/// Depth of the contour in the camera frame for a camera pose: the fixed depth when given (< 0),
/// else from the plane. (6.10)
Result<double> contour_depth(double depth_mm, double plane_z_abs, const Pose& T_abs_cam);

/// ω1 + ω2 of (6.4)-(6.6) about abs z for the controller's twist and the latest sighting.
ContourControlOutput contour_rotation(const ContourControlConfig& cfg, const Twist& V_tf_cmd, const ContourSighting& seen,
                                      const Pose& T_abs_tf, const Pose& T_abs_cam);

/// (6.3)-(6.6) around the hybrid controller's twist. No state.
ContourControlOutput contour_control(const ContourControlConfig& cfg, const Twist& V_tf_cmd, const ContourSighting& seen,
                                     const Pose& T_abs_ee, const Pose& T_ee_tf, const Pose& T_ee_cam, double dt_s);

}  // namespace visforce::skills
