// Frames and screw transforms (Appendix A.1-A.2), checked against definitions rather than
// against the printed formulas: rigid-body kinematics (the velocity of a body point is one
// physical vector whichever frame computes it), statics (a force applied at a point) and power.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "core/frames.hpp"
#include "core/units.hpp"
#include "no_allocation.hpp"

namespace visforce {
namespace {

class Random {
 public:
  explicit Random(unsigned seed) : gen_(seed) {}
  double uniform(double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(gen_); }
  Vec3 vec3(double s) { return Vec3(uniform(-s, s), uniform(-s, s), uniform(-s, s)); }
  Vec6 vec6(double s) {
    Vec6 v;
    v << vec3(s), vec3(s);
    return v;
  }
  Pose pose() {
    const Vec3 axis = vec3(1.0).normalized();
    const Mat3 R = Eigen::AngleAxisd(uniform(-kPi, kPi), axis).toRotationMatrix();
    return make_pose(R, vec3(1000.0));
  }

 private:
  std::mt19937 gen_;
};

TEST(Rotations, ElementaryRotationsTurnAxesTheRightWay) {
  EXPECT_TRUE((rot_z(kPi / 2) * Vec3::UnitX()).isApprox(Vec3::UnitY(), 1e-12));
  EXPECT_TRUE((rot_x(kPi / 2) * Vec3::UnitY()).isApprox(Vec3::UnitZ(), 1e-12));
  EXPECT_TRUE((rot_y(kPi / 2) * Vec3::UnitZ()).isApprox(Vec3::UnitX(), 1e-12));
  for (double a : {-2.0, -0.3, 0.0, 0.7, 3.0}) {
    EXPECT_TRUE(rot_x(a).isApprox(Eigen::AngleAxisd(a, Vec3::UnitX()).toRotationMatrix(), 1e-14));
    EXPECT_TRUE(rot_y(a).isApprox(Eigen::AngleAxisd(a, Vec3::UnitY()).toRotationMatrix(), 1e-14));
    EXPECT_TRUE(rot_z(a).isApprox(Eigen::AngleAxisd(a, Vec3::UnitZ()).toRotationMatrix(), 1e-14));
  }
}

TEST(Rotations, ClosedFormA6EqualsTheProductOfA5) {
  Random rnd(1);
  for (int i = 0; i < 200; ++i) {
    const Vec3 a = rnd.vec3(kPi);
    const Mat3 product = rot_z(a.z()) * rot_y(a.y()) * rot_x(a.x());  // (A.4)
    EXPECT_TRUE(rotation_from_angles(a).isApprox(product, 1e-13)) << a.transpose();
  }
}

TEST(Rotations, AnglesRoundTripAwayFromTheSingularity) {
  Random rnd(2);
  for (int i = 0; i < 500; ++i) {
    const Vec3 a(rnd.uniform(-kPi + 1e-6, kPi - 1e-6), rnd.uniform(-kPi / 2 + 1e-3, kPi / 2 - 1e-3),
                 rnd.uniform(-kPi + 1e-6, kPi - 1e-6));
    const Vec3 back = angles_from_rotation(rotation_from_angles(a));
    EXPECT_TRUE(back.isApprox(a, 1e-9)) << a.transpose() << " -> " << back.transpose();
    EXPECT_FALSE(angles_singular(rotation_from_angles(a)));
  }
}

TEST(Rotations, SingularCaseStillReproducesTheRotation) {
  for (double ay : {kPi / 2, -kPi / 2}) {
    for (double ax : {-1.0, 0.0, 0.4}) {
      for (double az : {-2.5, 0.0, 1.2}) {
        const Mat3 R = rotation_from_angles(Vec3(ax, ay, az));
        ASSERT_TRUE(angles_singular(R, 1e-9));
        const Vec3 back = angles_from_rotation(R);
        EXPECT_DOUBLE_EQ(back.x(), 0.0);
        EXPECT_NEAR(back.y(), ay, 1e-12);
        EXPECT_TRUE(rotation_from_angles(back).isApprox(R, 1e-12)) << ax << " " << az;
      }
    }
  }
}

TEST(Poses, RoundTripsAndInverse) {
  Random rnd(3);
  for (int i = 0; i < 100; ++i) {
    Vec6 v;
    v << rnd.vec3(500.0), rnd.uniform(-3, 3), rnd.uniform(-1.5, 1.5), rnd.uniform(-3, 3);
    const Pose T = pose_from_xyz_angles(v);
    EXPECT_TRUE(xyz_angles_from_pose(T).isApprox(v, 1e-9));
    const Vec3 p = rnd.vec3(100.0);
    EXPECT_TRUE((T.inverse() * (T * p)).isApprox(p, 1e-9));  // (A.2) and its inverse
    EXPECT_TRUE((T * T.inverse()).matrix().isApprox(Mat4::Identity(), 1e-12));
  }
  const Pose P = planar_pose(10.0, -5.0, kPi / 2, 3.0);
  EXPECT_TRUE((P * Vec3(1, 0, 0)).isApprox(Vec3(10, -4, 3), 1e-12));
}

TEST(Screws, CrossProductMatrixIsSkewSymmetricAndTheBookEntry23IsWrong) {
  Random rnd(4);
  for (int i = 0; i < 50; ++i) {
    const Vec3 t = rnd.vec3(100.0), x = rnd.vec3(10.0);
    EXPECT_TRUE((skew(t) * x).isApprox(t.cross(x), 1e-12));
    EXPECT_TRUE((skew(t) + skew(t).transpose()).isZero(0.0));
  }
  // The matrix as printed in (A.10): row 2 reads (T_z, 0, +T_x).
  const Vec3 t(1.0, 2.0, 3.0);
  Mat3 printed;
  printed << 0, -t.z(), t.y(), t.z(), 0, t.x(), -t.y(), t.x(), 0;
  EXPECT_FALSE((printed * Vec3::UnitZ()).isApprox(t.cross(Vec3::UnitZ())));
  EXPECT_EQ((printed - skew(t)).cwiseAbs().sum(), 2.0 * t.x());  // only entry (2,3) differs
}

// Velocity of a body point, computed in frame a and in frame b, is one physical vector.
TEST(Screws, BodyPointVelocityIsTheSameThroughEitherFrame) {
  Random rnd(5);
  for (int i = 0; i < 200; ++i) {
    const Pose T_w_a = rnd.pose(), T_w_b = rnd.pose();
    const Pose T_b_a = T_w_b.inverse() * T_w_a;
    const Twist V_a = rnd.vec6(50.0);
    const Twist V_b = transform_twist(T_b_a, V_a);
    const Vec3 p_w = rnd.vec3(800.0);  // any point of the moving body
    const Vec3 p_a = T_w_a.inverse() * p_w, p_b = T_w_b.inverse() * p_w;
    const Vec3 v_via_a = T_w_a.linear() * (V_a.head<3>() + V_a.tail<3>().cross(p_a));
    const Vec3 v_via_b = T_w_b.linear() * (V_b.head<3>() + V_b.tail<3>().cross(p_b));
    EXPECT_TRUE(v_via_a.isApprox(v_via_b, 1e-9)) << v_via_a.transpose() << " vs " << v_via_b.transpose();
    EXPECT_TRUE((T_w_a.linear() * V_a.tail<3>()).isApprox(T_w_b.linear() * V_b.tail<3>(), 1e-12));
  }
}

// The printed ordering R·[T]× is right only when T is taken in a's coordinates (R^T·T); with
// T expressed in b, as ^b_a H provides it, the correct form is [T]×·R.
TEST(Screws, PrintedOrderingNeedsTranslationInTheSourceFrame) {
  Random rnd(6);
  const Pose T_b_a = rnd.pose();
  const Mat3 R = T_b_a.linear();
  const Vec3 T = T_b_a.translation();
  const Mat6 S = velocity_screw_transform(T_b_a);
  Mat6 printed_with_T_in_b = S, printed_with_T_in_a = S;
  printed_with_T_in_b.topRightCorner<3, 3>() = R * skew(T);
  printed_with_T_in_a.topRightCorner<3, 3>() = R * skew(R.transpose() * T);
  EXPECT_FALSE(printed_with_T_in_b.isApprox(S, 1e-6));
  EXPECT_TRUE(printed_with_T_in_a.isApprox(S, 1e-12));
}

TEST(Screws, ForceAtAPointMapsToTheMomentAboutTheNewOrigin) {
  Random rnd(7);
  for (int i = 0; i < 200; ++i) {
    const Pose T_b_a = rnd.pose();
    const Vec3 F_a = rnd.vec3(100.0), p_a = rnd.vec3(300.0);
    Wrench W_a;
    W_a << F_a, p_a.cross(F_a);  // a force F applied at point p, moment about a's origin
    const Vec3 F_b = T_b_a.linear() * F_a, p_b = T_b_a * p_a;
    Wrench expected;
    expected << F_b, p_b.cross(F_b);
    EXPECT_TRUE(transform_wrench(T_b_a, W_a).isApprox(expected, 1e-9));
    EXPECT_TRUE((force_screw_transform(T_b_a) * W_a).isApprox(expected, 1e-9));
  }
}

TEST(Screws, PowerIsInvariant) {
  Random rnd(8);
  for (int i = 0; i < 500; ++i) {
    const Pose T_b_a = rnd.pose();
    const Twist V_a = rnd.vec6(100.0);
    const Wrench W_a = rnd.vec6(100.0);
    const double p_a = V_a.dot(W_a);
    const double p_b = transform_twist(T_b_a, V_a).dot(transform_wrench(T_b_a, W_a));
    EXPECT_NEAR(p_a, p_b, 1e-9 * (1.0 + std::abs(p_a)) + 1e-6);
  }
}

TEST(Screws, MatrixAndVectorFormsAgreeAndComposeAndInvert) {
  Random rnd(9);
  for (int i = 0; i < 100; ++i) {
    const Pose T_b_a = rnd.pose(), T_c_b = rnd.pose();
    const Twist V = rnd.vec6(10.0);
    const Wrench W = rnd.vec6(10.0);
    EXPECT_TRUE((velocity_screw_transform(T_b_a) * V).isApprox(transform_twist(T_b_a, V), 1e-12));
    EXPECT_TRUE((force_screw_transform(T_b_a) * W).isApprox(transform_wrench(T_b_a, W), 1e-12));
    EXPECT_TRUE((velocity_screw_transform(T_c_b) * velocity_screw_transform(T_b_a))
                    .isApprox(velocity_screw_transform(T_c_b * T_b_a), 1e-9));
    EXPECT_TRUE((velocity_screw_transform(T_b_a.inverse()) * velocity_screw_transform(T_b_a))
                    .isApprox(Mat6::Identity(), 1e-9));
    // Duality: S^f = (S^v)^-T.
    EXPECT_TRUE(force_screw_transform(T_b_a).isApprox(
        velocity_screw_transform(T_b_a).inverse().transpose(), 1e-9));
  }
}

TEST(Screws, NothingAllocates) {
  Random rnd(10);
  const Pose T = rnd.pose();
  const Twist V = rnd.vec6(1.0);
  Twist out = Twist::Zero();
  EXPECT_NO_ALLOCATION({
    out = transform_twist(T, V) + transform_wrench(T, V) + velocity_screw_transform(T) * V +
          force_screw_transform(T) * V + xyz_angles_from_pose(T * T.inverse());
  });
  EXPECT_TRUE(out.allFinite());
}

}  // namespace
}  // namespace visforce
