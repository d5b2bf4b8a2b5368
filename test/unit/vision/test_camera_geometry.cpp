// Pin-hole model (3.22)/(6.10), hand-eye transform (3.26)/(3.27) and the contour chain
// (6.11)–(6.16), against independent constructions.
#include <gtest/gtest.h>

#include <Eigen/SVD>
#include <cmath>

#include "core/units.hpp"
#include "no_allocation.hpp"
#include "vision/camera_model.hpp"
#include "vision/contour_geometry.hpp"

namespace visforce::vision {
namespace {

Mat3 e3_rotation() {
  Mat3 R;
  R << -0.01923, 0.99979, -0.00634,  //
      0.99981, 0.01928, 0.00173,     //
      0.00185, -0.00630, -0.99997;
  return R;
}

TEST(CameraModel, ProjectionAndBackProjectionAreInverse) {
  const CameraIntrinsics cam;
  const Vec3 P(12.0, -7.5, -200.0);
  const auto p = project(cam, P);
  ASSERT_TRUE(p.ok());
  // Similar triangles: x_p·μ_p / f = x / |z|.
  EXPECT_NEAR(p->x_p * cam.mu_p / cam.f, 12.0 / 200.0, 1e-12);
  EXPECT_NEAR(p->y_p * cam.mu_p / cam.f, -7.5 / 200.0, 1e-12);
  EXPECT_TRUE(back_project(cam, *p, -200.0).isApprox(P, 1e-12));
  EXPECT_NEAR(contour_offset_mm(cam, p->x_p, -200.0), 12.0, 1e-12);  // (6.10)
  EXPECT_EQ(project(cam, Vec3(1, 1, 5)).error(), Status::invalid_argument);
  const auto uv = to_image_plane(cam, 300.0, 100.0);
  EXPECT_DOUBLE_EQ(uv.x_p, 300.0 - 255.9);
  EXPECT_DOUBLE_EQ(uv.y_p, 256.0 - 100.0);
  EXPECT_DOUBLE_EQ(to_u(cam, uv.x_p), 300.0);
  EXPECT_DOUBLE_EQ(to_v(cam, uv.y_p), 100.0);
  // §6.5.1: 6.15 mm lens, 0.011 mm pixels, 200 mm away: about 3 px/mm; §7.4: 100 mm, 5.6 px/mm.
  EXPECT_NEAR(pixels_per_mm(cam, -200.0), 2.8, 0.1);
  EXPECT_NEAR(pixels_per_mm(cam, -100.0), 5.6, 0.1);
  // (5.4): a 50 mm wide object seen 150 px wide.
  EXPECT_NEAR(depth_from_width(cam, 50.0, 150.0), -50.0 * 6.146 / (150.0 * 0.011), 1e-12);
}

TEST(CameraModel, HandEyeTransformReproducesTsaisProjection) {
  // Tsai's model: p_t = R·p_ee + T, u = C_x + f/μ·x_t/z_t, v = C_y + f/μ·y_t/z_t (z_t out of
  // the camera). The book's camera frame from (3.27) must give the same pixel.
  const CameraIntrinsics cam;
  const Eigen::JacobiSVD<Mat3> svd(e3_rotation(), Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Mat3 R = svd.matrixU() * svd.matrixV().transpose();  // E.3 is rounded to 5 digits
  ASSERT_TRUE((R - e3_rotation()).cwiseAbs().maxCoeff() < 1e-4);
  const Vec3 T(51.178, -1.877, 218.613);
  const Pose T_ee_cam = camera_pose_from_tsai(R, T);
  for (const Vec3& P_ee : {Vec3(0, 0, 0), Vec3(10, -20, 5), Vec3(-30, 15, -12)}) {
    const Vec3 pt = R * P_ee + T;
    const double u = cam.c_x + cam.f / cam.mu_p * pt.x() / pt.z();
    const double v = cam.c_y + cam.f / cam.mu_p * pt.y() / pt.z();
    const Vec3 P_cam = T_ee_cam.inverse() * P_ee;
    EXPECT_LT(P_cam.z(), 0.0);  // in front of the camera: z into the camera is negative
    const auto p = project(cam, P_cam);
    ASSERT_TRUE(p.ok());
    EXPECT_NEAR(to_u(cam, p->x_p), u, 1e-9);
    EXPECT_NEAR(to_v(cam, p->y_p), v, 1e-9);
  }
  // Camera x to the right of the image, y up: a point displaced along +cam_x lands at larger u.
  const Vec3 P_cam(0, 0, -200);
  const auto p0 = project(cam, P_cam), p1 = project(cam, P_cam + Vec3(1, 0, 0)), p2 = project(cam, P_cam + Vec3(0, 1, 0));
  EXPECT_GT(to_u(cam, p1->x_p), to_u(cam, p0->x_p));
  EXPECT_LT(to_v(cam, p2->y_p), to_v(cam, p0->y_p));
}

TEST(ContourChain, FramesOffsetsAndCorrectionsMatchTheGeometry) {
  ContourChainInput in;
  in.x_p = 20.0;
  in.theta = 0.2;
  in.z_cam = -200.0;
  in.r_t = 12.5;
  in.T_abs_ee = make_pose(rot_z(0.5), Vec3(400, 300, 100));
  in.T_ee_cam = make_pose(rot_z(-0.1), Vec3(55, 0, 30));
  in.theta_t_abs = 0.7;
  in.F_y_t = 30.0;
  in.k_cam = 21.2;
  const auto out = contour_chain(in);
  ASSERT_TRUE(out.ok());
  // (6.10)
  const double x_cam = 20.0 * 0.011 * 200.0 / 6.146;
  EXPECT_NEAR(out->x_cam, x_cam, 1e-12);
  // The contour point and its offset along the normal (cos θ, sin θ), in the camera frame.
  const Vec3 c_cam(x_cam, 0, -200);
  const Vec3 oc_cam = c_cam + 12.5 * Vec3(std::cos(0.2), std::sin(0.2), 0);
  EXPECT_TRUE(out->T_cam_c.translation().isApprox(c_cam, 1e-12));
  EXPECT_TRUE(out->T_cam_oc.translation().isApprox(oc_cam, 1e-12));
  EXPECT_TRUE(out->T_cam_oc.linear().isApprox(rot_z(0.2), 1e-12));  // offset keeps the orientation
  // (6.13): absolute point by explicit composition of rotations and translations.
  const Vec3 oc_abs = Vec3(400, 300, 100) + rot_z(0.5) * (Vec3(55, 0, 30) + rot_z(-0.1) * oc_cam);
  EXPECT_TRUE(out->T_abs_oc.translation().isApprox(oc_abs, 1e-10));
  // (6.14): moved by F/k against the task y axis (-sin θ_t, cos θ_t).
  const Vec3 y_t(-std::sin(0.7), std::cos(0.7), 0);
  EXPECT_TRUE(out->T_abs_coc.translation().isApprox(oc_abs - 30.0 / 21.2 * y_t, 1e-10));
  EXPECT_NEAR(out->theta_abs, 0.5 - 0.1 + 0.2, 1e-12);
  EXPECT_NEAR(out->x_abs, out->T_abs_coc.translation().x(), 1e-15);
  // Bad inputs.
  in.z_cam = 10.0;
  EXPECT_EQ(contour_chain(in).error(), Status::invalid_argument);
}

TEST(ContourChain, ToolPoseAndItsComplianceCorrection) {
  const Pose T_abs_ee = make_pose(rot_z(1.0), Vec3(100, 50, 20));
  const Pose T_ee_t = make_pose(rot_z(-0.3), Vec3(0, 0, -220));
  const Pose m = measured_tool_pose(T_abs_ee, T_ee_t);  // (6.15)
  EXPECT_TRUE(m.translation().isApprox(Vec3(100, 50, -200), 1e-12));
  const double k_inv = 0.09, F = 30.0, th = 0.4;
  const Pose a = actual_tool_pose(m, th, F, k_inv);  // (6.16)
  const Vec3 shift = a.translation() - m.translation();
  EXPECT_NEAR(shift.norm(), F * k_inv, 1e-12);
  EXPECT_NEAR(shift.dot(Vec3(-std::sin(th), std::cos(th), 0)), -F * k_inv, 1e-12);
  EXPECT_TRUE(a.linear().isApprox(m.linear(), 1e-15));
  Pose r;
  EXPECT_NO_ALLOCATION(r = compliance_shift(m, th, F, k_inv));
  EXPECT_TRUE(r.isApprox(a, 1e-15));
}

}  // namespace
}  // namespace visforce::vision
