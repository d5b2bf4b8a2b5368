#include "vision/contour_geometry.hpp"

#include <cmath>

namespace visforce::vision {

Pose contour_frame(double x_cam, double theta, double z_cam) {
  return planar_pose(x_cam, 0.0, theta, z_cam);  // (6.11)
}

Pose offset_contour(const Pose& T_cam_c, double r_t) {
  const Mat3& R = T_cam_c.linear();
  // R(0,0) = cos θ, R(1,0) = sin θ: the contour normal in camera axes. (6.12)
  const Vec3 shift(R(0, 0) * r_t, R(1, 0) * r_t, 0.0);
  return make_pose(Mat3::Identity(), shift) * T_cam_c;
}

Pose absolute_offset_contour(const Pose& T_abs_ee, const Pose& T_ee_cam, const Pose& T_cam_oc) {
  return T_abs_ee * T_ee_cam * T_cam_oc;  // (6.13)
}

Pose compliance_shift(const Pose& T_abs_x, double theta_t_abs, double F_y_t, double compliance) {
  const Vec3 shift(std::sin(theta_t_abs) * F_y_t * compliance, -std::cos(theta_t_abs) * F_y_t * compliance, 0.0);
  return make_pose(Mat3::Identity(), shift) * T_abs_x;  // (6.14), (6.16)
}

Pose corrected_offset_contour(const Pose& T_abs_oc, double theta_t_abs, double F_y_t, double k_cam) {
  return compliance_shift(T_abs_oc, theta_t_abs, F_y_t, 1.0 / k_cam);  // (6.14)
}

Pose measured_tool_pose(const Pose& T_abs_ee, const Pose& T_ee_t) { return T_abs_ee * T_ee_t; }  // (6.15)

Pose actual_tool_pose(const Pose& T_abs_t_measured, double theta_t_abs, double F_y_t, double k_inv_t) {
  return compliance_shift(T_abs_t_measured, theta_t_abs, F_y_t, k_inv_t);  // (6.16)
}

Result<ContourChainOutput> contour_chain(const ContourChainInput& in) {
  if (!(in.z_cam < 0.0) || !(in.k_cam > 0.0) || !(in.camera.f > 0.0) || !(in.camera.mu_p > 0.0)) {
    return Status::invalid_argument;
  }
  ContourChainOutput out;
  out.x_cam = contour_offset_mm(in.camera, in.x_p, in.z_cam);  // (6.10)
  out.T_cam_c = contour_frame(out.x_cam, in.theta, in.z_cam);  // (6.11)
  out.T_cam_oc = offset_contour(out.T_cam_c, in.r_t);          // (6.12)
  out.T_abs_oc = absolute_offset_contour(in.T_abs_ee, in.T_ee_cam, out.T_cam_oc);  // (6.13)
  out.T_abs_coc = corrected_offset_contour(out.T_abs_oc, in.theta_t_abs, in.F_y_t, in.k_cam);  // (6.14)
  out.x_abs = out.T_abs_coc.translation().x();
  out.y_abs = out.T_abs_coc.translation().y();
  const Mat3& R = out.T_abs_coc.linear();
  out.theta_abs = std::atan2(R(1, 0), R(0, 0));
  return out;
}

}  // namespace visforce::vision
