#pragma once
// Hand-eye calibration of an eye-in-hand camera with one calibration point (§3.9.5–3.9.6): the
// robot moves the end effector to many known poses; the camera measures the centroid (u, v) of
// the fixed point each time. The point's position relative to the end effector follows from
// (3.23)–(3.25); a Tsai-style calibration then finds the camera: a linear least-squares stage
// for the rotation and T_x, T_y (Tsai's non-coplanar form; s_x = 1 is checked, not fitted),
// a linear stage for f and T_z, and a Levenberg–Marquardt refinement of all of R, T, f, C_x,
// C_y (and optionally κ_1) on the pixel residuals. The result maps end-effector coordinates to
// Tsai's camera frame (3.26); ^ee_cam H follows by (3.27).
#include <stdexcept>
#include <string>
#include <vector>

#include "core/frames.hpp"

namespace visforce::calib {

/// Most poses one calibration takes.
inline constexpr int kMaxCalibrationPoses = 1000;

struct CalibError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// One robot pose and the measured image of the calibration point.
struct CalibSample {
  Vec6 ee_pose = Vec6::Zero();  ///< ^abs_ee H as [x y z α_x α_y α_z] (mm, rad), R = Rz·Ry·Rx
  double u = 0.0;               ///< centroid of the calibration circle (pixels, right)
  double v = 0.0;               ///< (pixels, down)
};

struct CalibOptions {
  Vec3 point_abs = Vec3::Zero();  ///< ^abs_cp P, the calibration point in absolute coordinates (mm)
  double mu_p = 0.011;            ///< pixel size (mm/pixel), a fixed constant of the camera
  double c_x0 = 255.5;            ///< initial principal point (the image centre)
  double c_y0 = 255.5;
  bool refine_centre = true;      ///< refine C_x, C_y in the nonlinear stage
  bool estimate_kappa1 = false;   ///< fit Tsai's radial distortion κ_1 (mm⁻²)
  int max_iterations = 200;
};

struct CalibResult {
  double f = 0.0;       ///< focal length (mm)
  double c_x = 0.0;     ///< principal point (pixels)
  double c_y = 0.0;
  double kappa1 = 0.0;  ///< mm⁻² (0 unless estimated)
  double s_x_linear = 0.0;  ///< scale factor seen by the linear stage (≈ 1 for a sound data set)
  Mat3 R = Mat3::Identity();  ///< Tsai's R: p_tsai = R·p_ee + T (3.26)
  Vec3 T = Vec3::Zero();
  Vec3 angles = Vec3::Zero();  ///< α_x, α_y, α_z of R = Rz·Ry·Rx
  Pose T_ee_cam = Pose::Identity();  ///< ^ee_cam H (3.27): camera x right, y up, z into the camera
  double rms_px = 0.0;     ///< RMS reprojection error after refinement
  double max_px = 0.0;
  double rms_px_linear = 0.0;  ///< RMS after the linear stages
  int iterations = 0;
  int poses = 0;
};

/// Relative point positions ^ee_cp P(i) = [^abs_ee H(i)]⁻¹·^abs_cp P. (3.23)–(3.25)
std::vector<Vec3> relative_points(const std::vector<CalibSample>& samples, const Vec3& point_abs);

/// The full calibration; CalibError for too few poses or degenerate pose sets.
CalibResult calibrate_hand_eye(const std::vector<CalibSample>& samples, const CalibOptions& options);

/// Pixel coordinates of the ee-frame point P_ee under a calibration (forward model).
Vec2 project_point(const CalibResult& cal, double mu_p, const Vec3& P_ee);

/// Parses the CSV format of docs/calibration.md: header `x,y,z,alpha_x,alpha_y,alpha_z,u,v`,
/// `#` comments, optionally a line `# point: X,Y,Z` giving ^abs_cp P. Throws CalibError with
/// the line number for malformed input.
struct CalibData {
  std::vector<CalibSample> samples;
  bool has_point = false;
  Vec3 point_abs = Vec3::Zero();
};
CalibData parse_calibration_csv(const std::string& text);

/// The result in the layout of Appendix E.3, followed by ^ee_cam H (3.27) and the residuals.
std::string format_calibration(const CalibResult& r);

}  // namespace visforce::calib
