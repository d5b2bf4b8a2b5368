#include "vision/camera_model.hpp"

#include <Eigen/SVD>
#include <cmath>

namespace visforce::vision {

Vec3 back_project(const CameraIntrinsics& cam, const ImagePlanePoint& p, double z_cam) {
  // (3.22)
  return Vec3(-z_cam * p.x_p * cam.mu_p / cam.f, -z_cam * p.y_p * cam.mu_p / cam.f, z_cam);
}

Result<ImagePlanePoint> project(const CameraIntrinsics& cam, const Vec3& P_cam) {
  if (!(P_cam.z() < 0.0) || !(cam.f > 0.0) || !(cam.mu_p > 0.0)) return Status::invalid_argument;
  // (3.22) solved for the image-plane coordinates.
  return ImagePlanePoint{-P_cam.x() * cam.f / (P_cam.z() * cam.mu_p), -P_cam.y() * cam.f / (P_cam.z() * cam.mu_p)};
}

double contour_offset_mm(const CameraIntrinsics& cam, double x_p, double z_cam) {
  return -x_p * cam.mu_p * z_cam / cam.f;  // (6.10)
}

double pixels_per_mm(const CameraIntrinsics& cam, double z_cam) { return cam.f / (cam.mu_p * std::fabs(z_cam)); }

double depth_from_width(const CameraIntrinsics& cam, double x_w, double w_p) {
  return -x_w * cam.f / (w_p * cam.mu_p);  // (5.4)
}

Pose camera_pose_from_tsai(const Mat3& R, const Vec3& T) {
  // Printed calibrations are rounded: use the nearest rotation (polar factor of R).
  const Eigen::JacobiSVD<Mat3> svd(R, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Mat3 Rn = svd.matrixU() * svd.matrixV().transpose();
  if (Rn.determinant() < 0.0) {
    Mat3 D = Mat3::Identity();
    D(2, 2) = -1.0;
    Rn = svd.matrixU() * D * svd.matrixV().transpose();
  }
  const Pose H_tsai = make_pose(Rn, T);  // (3.26)
  return H_tsai.inverse() * make_pose(rot_x(3.14159265358979323846), Vec3::Zero());  // (3.27)
}

}  // namespace visforce::vision
