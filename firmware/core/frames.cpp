#include "core/frames.hpp"

#include <cmath>

namespace visforce {

Mat3 rot_x(double a) {
  const double c = std::cos(a), s = std::sin(a);
  Mat3 R;
  R << 1, 0, 0,  //
      0, c, -s,  //
      0, s, c;
  return R;
}

Mat3 rot_y(double a) {
  const double c = std::cos(a), s = std::sin(a);
  Mat3 R;
  R << c, 0, s,  //
      0, 1, 0,   //
      -s, 0, c;
  return R;
}

Mat3 rot_z(double a) {
  const double c = std::cos(a), s = std::sin(a);
  Mat3 R;
  R << c, -s, 0,  //
      s, c, 0,    //
      0, 0, 1;
  return R;
}

// (A.6)
Mat3 rotation_from_angles(const Vec3& alpha) {
  const double cx = std::cos(alpha.x()), sx = std::sin(alpha.x());
  const double cy = std::cos(alpha.y()), sy = std::sin(alpha.y());
  const double cz = std::cos(alpha.z()), sz = std::sin(alpha.z());
  Mat3 R;
  R << cz * cy, cz * sy * sx - sz * cx, cz * sy * cx + sz * sx,  //
      sz * cy, sz * sy * sx + cz * cx, sz * sy * cx - cz * sx,   //
      -sy, cy * sx, cy * cx;
  return R;
}

bool angles_singular(const Mat3& R, double tolerance) {
  return std::hypot(R(0, 0), R(1, 0)) <= tolerance;
}

// (A.6) inverted: R(2,0) = -sin(αy); R(2,1)/R(2,2) give αx; R(1,0)/R(0,0) give αz.
Vec3 angles_from_rotation(const Mat3& R) {
  const double cy = std::hypot(R(0, 0), R(1, 0));
  const double ay = std::atan2(-R(2, 0), cy);
  if (cy > 1e-12) {
    return Vec3(std::atan2(R(2, 1), R(2, 2)), ay, std::atan2(R(1, 0), R(0, 0)));
  }
  // Singular: cos(αy) = 0. With αx = 0 the matrix reduces to
  // [0 -sz ±cz; 0 cz ±sz; ∓1 0 0], so αz follows from the second column.
  return Vec3(0.0, ay, std::atan2(-R(0, 1), R(1, 1)));
}

Pose make_pose(const Mat3& R, const Vec3& T) {
  Pose p = Pose::Identity();
  p.linear() = R;
  p.translation() = T;
  return p;
}

Pose pose_from_xyz_angles(const Vec6& v) {
  return make_pose(rotation_from_angles(v.tail<3>()), v.head<3>());
}

Vec6 xyz_angles_from_pose(const Pose& T) {
  Vec6 v;
  v.head<3>() = T.translation();
  v.tail<3>() = angles_from_rotation(T.linear());
  return v;
}

Pose planar_pose(double x, double y, double theta, double z) {
  return make_pose(rot_z(theta), Vec3(x, y, z));
}

// (A.10), corrected
Mat3 skew(const Vec3& t) {
  Mat3 S;
  S << 0, -t.z(), t.y(),  //
      t.z(), 0, -t.x(),   //
      -t.y(), t.x(), 0;
  return S;
}

// (A.9)
Mat6 velocity_screw_transform(const Pose& T_b_a) {
  const Mat3 R = T_b_a.linear();
  Mat6 S = Mat6::Zero();
  S.topLeftCorner<3, 3>() = R;
  S.topRightCorner<3, 3>() = skew(T_b_a.translation()) * R;
  S.bottomRightCorner<3, 3>() = R;
  return S;
}

// (A.15)
Mat6 force_screw_transform(const Pose& T_b_a) {
  const Mat3 R = T_b_a.linear();
  Mat6 S = Mat6::Zero();
  S.topLeftCorner<3, 3>() = R;
  S.bottomLeftCorner<3, 3>() = skew(T_b_a.translation()) * R;
  S.bottomRightCorner<3, 3>() = R;
  return S;
}

// (A.11), (A.12)
Twist transform_twist(const Pose& T_b_a, const Twist& V_a) {
  const Mat3 R = T_b_a.linear();
  const Vec3 w_b = R * V_a.tail<3>();
  Twist V_b;
  V_b.head<3>() = R * V_a.head<3>() + T_b_a.translation().cross(w_b);
  V_b.tail<3>() = w_b;
  return V_b;
}

// (A.15)
Wrench transform_wrench(const Pose& T_b_a, const Wrench& W_a) {
  const Mat3 R = T_b_a.linear();
  const Vec3 F_b = R * W_a.head<3>();
  Wrench W_b;
  W_b.head<3>() = F_b;
  W_b.tail<3>() = R * W_a.tail<3>() + T_b_a.translation().cross(F_b);
  return W_b;
}

}  // namespace visforce
