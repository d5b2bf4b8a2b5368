#include "sensors/camera_models.hpp"

#include <Eigen/SVD>
#include <numbers>

namespace visforce::emu {

CameraIntrinsics sony_xc77() { return CameraIntrinsics{}; }

CameraIntrinsics sony_xc55bb() {
  CameraIntrinsics c;
  c.mu_mm = 0.0074;
  c.width = 640;
  c.height = 480;
  c.cx = 319.5;
  c.cy = 239.5;
  c.frame_rate_hz = 30.0;
  c.field_interval_s = 1.0 / 60.0;
  return c;
}

Pose ee_camera_from_tsai(const Mat3& R_tsai, const Vec3& T_tsai) {
  const Eigen::JacobiSVD<Mat3> svd(R_tsai, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Mat3 R = svd.matrixU() * svd.matrixV().transpose();
  if (R.determinant() < 0.0) {
    Mat3 U = svd.matrixU();
    U.col(2) *= -1.0;
    R = U * svd.matrixV().transpose();
  }
  const Pose H = make_pose(R, T_tsai);  // Tsai's H_cam: p_tsai = R·p_ee + T
  return H.inverse() * make_pose(rot_x(std::numbers::pi), Vec3::Zero());  // z into the camera
}

namespace {

// A calibration result as Appendix E prints it: focal length, principal point, Tsai's R and T.
HandEye printed_calibration(double f, double cx, double cy, const Mat3& R, const Vec3& T) {
  HandEye h;
  h.intrinsics = sony_xc77();
  h.intrinsics.f_mm = f;
  h.intrinsics.cx = cx;
  h.intrinsics.cy = cy;
  h.T_ee_cam = ee_camera_from_tsai(R, T);
  return h;
}

}  // namespace

HandEye ahead_mounting_e3() {
  Mat3 R;
  R << -0.01923, 0.99979, -0.00634,  //
      0.99981, 0.01928, 0.00173,     //
      0.00185, -0.00630, -0.99997;
  return printed_calibration(6.146, 255.9, 256.0, R, Vec3(0.51178e2, -0.01877e2, 2.18613e2));
}

HandEye lateral_mounting_e4() {
  Mat3 R;
  R << -4.558e-2, 9.989e-1, 6.706e-3,  //
      9.987e-1, 4.571e-2, -2.079e-2,   //
      -2.108e-2, 5.750e-3, -9.998e-1;
  return printed_calibration(6.192, 255.4, 256.9, R, Vec3(6.500e-2, -1.467e2, 4.560e1));
}

Pose camera_over_tool(double height, double offset, double azimuth) {
  return make_pose(Mat3::Identity(),
                   Vec3(offset * std::cos(azimuth), offset * std::sin(azimuth), height));
}

bool project(const CameraIntrinsics& c, const Vec3& p, Vec2& uv) {
  if (!(p.z() < 0.0)) return false;
  const double xp = -p.x() * c.f_mm / (p.z() * c.mu_mm);  // the pinhole solved for x_p, y_p
  const double yp = -p.y() * c.f_mm / (p.z() * c.mu_mm);
  uv = Vec2(c.cx + xp, c.cy - yp);
  return true;
}

Vec3 ray_direction(const CameraIntrinsics& c, double u, double v) {
  const double s = c.mu_mm / c.f_mm;
  return Vec3((u - c.cx) * s, (c.cy - v) * s, -1.0);  // the pinhole at z = −1
}

}  // namespace visforce::emu
