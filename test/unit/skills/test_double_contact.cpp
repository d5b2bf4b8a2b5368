#include <gtest/gtest.h>

#include <cmath>

#include "core/units.hpp"
#include "no_allocation.hpp"
#include "skills/double_contact.hpp"

namespace visforce::skills {
namespace {

// The book's mounting: camera y axis from A to B (ahead), camera z up, end effector z down.
// A rotation about abs z (up) is minus the rotation about the end effector's z.
DoubleContactGeometry book_geometry(double heading, double r_AB) {
  DoubleContactGeometry g;
  g.cam_y = Vec2(std::cos(heading), std::sin(heading));
  g.cam_x = Vec2(std::sin(heading), -std::cos(heading));  // right of the camera's y
  g.r_AB = r_AB * g.cam_y;
  return g;
}

TEST(DoubleContact, Omega1IsThePrintedLawForTheBookMounting) {  // (6.4)
  for (double heading : {0.0, 0.7, -2.0}) {
    const auto g = book_geometry(heading, 55.0);
    for (double x : {-3.0, 0.5, 4.0}) {
      const double up = omega1_up(3.0, x, g).value();
      EXPECT_NEAR(-up, omega1_printed(3.0, x, 55.0), 1e-12);
      // Geometry: turning by ω·dt moves B along cam_x by ω·dt·(ẑ × r_AB)·cam_x = K·x·dt.
      const double dt = 1e-3;
      const Vec2 dB = up * dt * perp(g.r_AB);
      EXPECT_NEAR(dB.dot(g.cam_x), 3.0 * x * dt, 1e-12);
    }
  }
  DoubleContactGeometry bad;
  bad.r_AB = Vec2(55.0, 0.0);
  bad.cam_x = Vec2(1.0, 0.0);
  EXPECT_EQ(omega1_up(3.0, 1.0, bad).error(), Status::ill_conditioned);
}

TEST(DoubleContact, Omega2KeepsBOnTheTangentAndMatchesThePrintedForm) {  // (6.5), (6.6)
  for (double heading : {0.0, 1.1}) {
    const auto g = book_geometry(heading, 55.0);
    for (double theta : {-0.4, 0.0, 0.3}) {
      for (double gamma : {-0.2, 0.0, 0.25}) {
        // v_A at angle γ clockwise from cam y (in the image seen from the camera).
        const double v = 25.0;
        const Vec2 v_A = v * (std::cos(gamma) * g.cam_y + std::sin(gamma) * g.cam_x);
        const Vec2 t_B = contour_tangent_abs(theta, g);
        const double w_up = omega2_up(v_A, t_B, g).value();
        // (6.5): v_B = ω ẑ × r_AB + v_A is parallel to t_B.
        const Vec2 v_B = w_up * perp(g.r_AB) + v_A;
        EXPECT_NEAR(cross2(v_B, t_B), 0.0, 1e-9);
        EXPECT_NEAR(-w_up, omega2_printed(v, theta, gamma, 55.0), 1e-12)
            << "heading " << heading << " θ " << theta << " γ " << gamma;
      }
    }
  }
}

TEST(DoubleContact, GeometryFromPoses) {
  // End effector with z down at (100, 50, 300), heading 30°; camera 55 mm ahead, 200 mm above the
  // plane z = 0, looking down (camera z up).
  const double psi = kPi / 6.0;
  const Pose T_abs_ee = make_pose(rot_z(psi) * rot_x(kPi), Vec3(100.0, 50.0, 300.0));
  Mat3 R_ee_cam;
  R_ee_cam << 0, 1, 0, 1, 0, 0, 0, 0, -1;
  const Pose T_ee_cam = make_pose(R_ee_cam, Vec3(55.0, 0.0, 100.0));
  const Pose T_ee_tf = make_pose(Mat3::Identity(), Vec3(0.0, 0.0, 300.0));  // tool centre on z = 0
  const auto g = geometry_from_poses(T_abs_ee * T_ee_tf, T_abs_ee * T_ee_cam, 0.0).value();
  EXPECT_NEAR(g.r_AB.x(), 55.0 * std::cos(psi), 1e-9);
  EXPECT_NEAR(g.r_AB.y(), 55.0 * std::sin(psi), 1e-9);
  EXPECT_NEAR(g.cam_x.x(), std::sin(psi), 1e-12);
  EXPECT_NEAR(g.cam_x.y(), -std::cos(psi), 1e-12);
  EXPECT_NEAR(plane_depth_in_camera(T_abs_ee * T_ee_cam, 0.0).value(), -200.0, 1e-9);
}

TEST(DoubleContact, RelationAbsorbsTheEndEffectorRotation) {  // (6.3)
  const Pose T_abs_ee = make_pose(rot_z(0.3) * rot_x(kPi), Vec3(0.0, 0.0, 300.0));
  const Pose T_ee_tf = make_pose(rot_z(0.2), Vec3(0.0, 0.0, 300.0));
  Twist V = Twist::Zero();
  V(0) = 25.0;
  V(1) = 2.0;
  V(5) = 0.1;  // task frame rotation about its (downward) z
  const double w_vs = 0.5, dt = 0.01;
  DoubleContactCommand c{};
  EXPECT_NO_ALLOCATION({ c = compose_double_contact(V, w_vs, T_abs_ee, T_ee_tf, dt); });
  // The task frame turns at −0.1 about abs z (its z is down), the end effector at +0.5.
  const Pose T_abs_ee_next = make_pose(rot_z(w_vs * dt) * T_abs_ee.linear(), T_abs_ee.translation());
  const Pose T_abs_tf_next = T_abs_ee_next * c.T_ee_tf_next;
  const Pose T_abs_tf = T_abs_ee * T_ee_tf;
  const Mat3 expected = rot_z(-0.1 * dt) * T_abs_tf.linear();
  EXPECT_LT((T_abs_tf_next.linear() - expected).norm(), 1e-12);
  EXPECT_LT((c.T_ee_tf_next.translation() - T_ee_tf.translation()).norm(), 1e-12);
  // Physical twist: the translation of V, no θz of the task frame, the end effector's turn.
  EXPECT_DOUBLE_EQ(c.V_tf_phys(0), 25.0);
  EXPECT_DOUBLE_EQ(c.V_tf_phys(1), 2.0);
  EXPECT_NEAR(c.V_tf_phys(5), -w_vs, 1e-12) << "abs +z is the task frame's −z";
  // At the ee origin the tool centre's velocity plus ω × (tool arm on the axis) = same linear
  // velocity (the tool centre is on the rotation axis).
  const Vec3 v_abs_ee = T_abs_ee.linear() * c.V_ee.head<3>();
  const Vec3 v_abs_tf = T_abs_tf.linear() * c.V_tf_phys.head<3>();
  EXPECT_LT((v_abs_ee - v_abs_tf).norm(), 1e-9);
}

}  // namespace
}  // namespace visforce::skills
