#pragma once
// From a contour seen in the image to the tool path in absolute coordinates (§6.4.3–6.4.4):
// the contour frame in the camera (6.11), the tool-radius offset (6.12), the absolute pose
// through the robot pose and the hand-eye transform (6.13), the camera-setup compliance
// correction (6.14), and the tool pose with its compliance correction (6.15)/(6.16).
//
// The robot pose T_abs_ee (forward kinematics of q at the image's time stamp) is an input: the
// caller computes it, so this module does not depend on the robot model.

#include "core/frames.hpp"
#include "core/status.hpp"
#include "vision/camera_model.hpp"

namespace visforce::vision {

/// ^cam_c H: origin on the contour at (^c_cam x, 0, ^c_cam z), x normal and y tangent to the
/// contour, rotated by ^c θ about z. (6.11)
Pose contour_frame(double x_cam, double theta, double z_cam);

/// ^cam_oc H: the contour frame moved by the tool radius r_t along its normal (its x axis), in
/// camera coordinates. (6.12)
Pose offset_contour(const Pose& T_cam_c, double r_t);

/// ^abs_oc H = ^abs_ee H · ^ee_cam H · ^cam_oc H. (6.13)
Pose absolute_offset_contour(const Pose& T_abs_ee, const Pose& T_ee_cam, const Pose& T_cam_oc);

/// The translation of (6.14)/(6.16) applied on the left of `T_abs_x`: a shift by
/// (sin θ, -cos θ, 0)·F_y·compliance, i.e. by -F_y·compliance along the task frame's y axis
/// (-sin θ, cos θ) whose angle in abs is θ = ^abs_t θ_z. (6.14), (6.16)
Pose compliance_shift(const Pose& T_abs_x, double theta_t_abs, double F_y_t, double compliance);

/// ^abs_coc H: the offset contour corrected for the camera-setup stiffness ^cam k (N/mm). (6.14)
Pose corrected_offset_contour(const Pose& T_abs_oc, double theta_t_abs, double F_y_t, double k_cam);

/// ^abs_t H^m = ^abs_ee H · ^ee_t H. (6.15)
Pose measured_tool_pose(const Pose& T_abs_ee, const Pose& T_ee_t);

/// ^abs_t H^a: the measured tool pose corrected for the tool compliance ^t k^inv (mm/N). (6.16)
Pose actual_tool_pose(const Pose& T_abs_t_measured, double theta_t_abs, double F_y_t, double k_inv_t);

/// Everything the contour chain needs for one image.
struct ContourChainInput {
  double x_p = 0.0;       ///< ^c x_p (pixels) from the tangent model
  double theta = 0.0;     ///< ^c θ (rad)
  double z_cam = -200.0;  ///< depth of the object plane in the camera frame (mm, < 0)
  double r_t = 12.5;      ///< tool radius (mm)
  CameraIntrinsics camera{};
  Pose T_abs_ee = Pose::Identity();  ///< robot pose at the image's time stamp (FK of q)
  Pose T_ee_cam = Pose::Identity();  ///< hand-eye calibration (3.27)
  double theta_t_abs = 0.0;          ///< ^abs_t θ_z at the current contact
  double F_y_t = 0.0;                ///< normal contact force ^t F_y (N)
  double k_cam = 21.2;               ///< camera-setup stiffness (N/mm), §7.4
};

struct ContourChainOutput {
  double x_cam = 0.0;  ///< ^c_cam x (mm) (6.10)
  Pose T_cam_c = Pose::Identity();
  Pose T_cam_oc = Pose::Identity();
  Pose T_abs_oc = Pose::Identity();
  Pose T_abs_coc = Pose::Identity();
  /// The logged path entry of §6.4.5: position and angle of ^abs_coc H in the plane.
  double x_abs = 0.0;
  double y_abs = 0.0;
  double theta_abs = 0.0;
};

/// (6.10)–(6.14) in one call; `invalid_argument` for z_cam >= 0 or k_cam <= 0.
Result<ContourChainOutput> contour_chain(const ContourChainInput& in);

}  // namespace visforce::vision
