// Twist -> joint velocities (§3.1.3, Fig. 3.4): exact away from singularities, damped least
// squares (checked by its optimality condition) near them, uniform scaling at the velocity limits.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include "core/units.hpp"
#include "no_allocation.hpp"
#include "robot/joint_velocity.hpp"
#include "robot/kuka361.hpp"

namespace visforce::robot {
namespace {

Mat6 weighted(const Mat6& J, double L) {
  Mat6 WJ = J;
  WJ.topRows<3>() /= L;
  return WJ;
}

double independent_sigma_min(const Mat6& WJ) {
  const Eigen::SelfAdjointEigenSolver<Mat6> eig(WJ.transpose() * WJ);
  return std::sqrt(std::max(0.0, eig.eigenvalues()[0]));
}

// A configuration well away from the three singularities (stretched elbow, wrist centre on
// axis 1, q5 = 0), drawn at random until σ_min of W·J is comfortably above the threshold.
JointVec regular_q(std::mt19937& gen, const Kuka361& robot, double min_sigma) {
  std::uniform_real_distribution<double> u(-1.5, 1.5);
  for (;;) {
    JointVec q;
    for (int j = 0; j < 6; ++j) q[j] = u(gen);
    if (independent_sigma_min(weighted(robot.jacobian_ee(q), 500.0)) > min_sigma) return q;
  }
}

Twist random_twist(std::mt19937& gen, double v, double w) {
  std::uniform_real_distribution<double> u(-1, 1);
  Twist V;
  V << v * u(gen), v * u(gen), v * u(gen), w * u(gen), w * u(gen), w * u(gen);
  return V;
}

// The solver before its structured rewrite (eigenvalues of M each step, LU for the exact
// solve), kept as the reference the new one must agree with.
JointVelocityCommand reference_solve(const Mat6& J, const Twist& V, const JointVec& qdot_max,
                                     const DlsParameters& params = {}) {
  JointVelocityCommand out;
  const double L = params.characteristic_length_mm;
  Mat6 WJ = J;
  WJ.topRows<3>() /= L;
  Twist WV = V;
  WV.head<3>() /= L;
  const Mat6 M = WJ * WJ.transpose();
  const Eigen::SelfAdjointEigenSolver<Mat6> eig(M, Eigen::EigenvaluesOnly);
  const Vec6 sigma2 = eig.info() == Eigen::Success ? Vec6(eig.eigenvalues().cwiseMax(0.0)) : Vec6::Zero();
  out.sigma_min = std::sqrt(sigma2[0]);
  out.manipulability = std::sqrt(sigma2.prod());
  const double eps = params.sigma_threshold;
  double lambda2 = 0.0;
  if (out.sigma_min < eps) {
    const double r = out.sigma_min / eps;
    lambda2 = (1.0 - r * r) * params.max_damping * params.max_damping;
  }
  out.damping = std::sqrt(lambda2);
  JointVec qdot;
  if (lambda2 == 0.0) {
    qdot = Eigen::PartialPivLU<Mat6>(WJ).solve(WV);
    out.status = JointSolveStatus::ok;
  } else {
    Mat6 Md = M;
    Md.diagonal().array() += lambda2;
    qdot = WJ.transpose() * Eigen::LLT<Mat6>(Md).solve(WV);
    out.status = JointSolveStatus::near_singular;
  }
  for (int j = 0; j < kJoints; ++j) {
    const double a = std::abs(qdot[j]);
    if (a * out.scale > qdot_max[j]) {
      out.scale = qdot_max[j] / a;
      out.limiting_joint = j;
    }
  }
  out.qdot = out.scale * qdot;
  return out;
}

// The same command as the reference solver, to 1e-9 relative, on random configurations and on
// configurations approaching each of the three singularities (wrist q5 → 0, stretched elbow,
// wrist centre over axis 1), across the damping threshold.
TEST(TwistToJoint, AgreesWithTheReferenceSolver) {
  std::mt19937 gen(25);
  std::uniform_real_distribution<double> u(-1.5, 1.5);
  const Kuka361 robot(kComradeSigns);
  const DlsParameters p;
  int damped = 0, exact = 0;
  auto check = [&](const JointVec& q, const Twist& V, const JointVec& limits) {
    const Mat6 J = robot.jacobian_ee(q);
    const JointVelocityCommand c = twist_to_joint_velocities(J, V, limits);
    const JointVelocityCommand r = reference_solve(J, V, limits);
    const double rs = std::abs(r.sigma_min - p.sigma_threshold);
    if (rs < 1e-12) return;  // on the threshold itself either branch is right
    ASSERT_EQ(c.status, r.status) << q.transpose();
    EXPECT_LE((c.qdot - r.qdot).norm(), 1e-9 * r.qdot.norm() + 1e-15) << q.transpose();
    EXPECT_NEAR(c.scale, r.scale, 1e-9 * r.scale);
    EXPECT_EQ(c.limiting_joint, r.limiting_joint);
    EXPECT_NEAR(c.damping, r.damping, 1e-9 * p.max_damping);
    EXPECT_NEAR(c.manipulability, r.manipulability, 1e-9 * (r.manipulability + 1e-9));
    if (r.status == JointSolveStatus::near_singular) {
      ++damped;
      EXPECT_NEAR(c.sigma_min, r.sigma_min, 1e-12);
    } else {
      ++exact;
      EXPECT_EQ(c.sigma_min, p.sigma_threshold);
      EXPECT_NEAR(weighted_sigma_min(J), r.sigma_min, 1e-12);
    }
  };
  for (int i = 0; i < 2000; ++i) {
    JointVec q;
    for (int j = 0; j < 6; ++j) q[j] = u(gen);
    const JointVec limits = i % 2 == 0 ? JointVec::Constant(1.0) : JointVec::Constant(1e9);
    check(q, random_twist(gen, 50.0, 0.1), limits);
  }
  for (double t : {0.1, 0.05, 0.041, 0.039, 0.03, 0.01, 1e-3, 1e-6, 0.0}) {
    for (int i = 0; i < 20; ++i) {
      JointVec q;
      for (int j = 0; j < 6; ++j) q[j] = u(gen);
      JointVec qw = q, qe = q, qs = q;
      qw[4] = t;  // wrist: axes 4 and 6 aligned
      qe[2] = t;  // elbow stretched (θ3 offset π/2 makes q3 = 0 the stretched arm)
      check(qw, random_twist(gen, 20.0, 0.05), JointVec::Constant(1.0));
      check(qe, random_twist(gen, 20.0, 0.05), JointVec::Constant(1.0));
      qs[1] = 0.0;
      qs[2] = t;
      check(qs, random_twist(gen, 20.0, 0.05), JointVec::Constant(1.0));
    }
  }
  EXPECT_GT(damped, 100);
  EXPECT_GT(exact, 1000);
}

TEST(TwistToJoint, ReproducesTheTwistAwayFromSingularities) {
  std::mt19937 gen(21);
  const Kuka361 robot(kComradeSigns);
  const JointVec limits = JointVec::Constant(1.0);
  for (int i = 0; i < 300; ++i) {
    const JointVec q = regular_q(gen, robot, 0.08);
    const Mat6 J = robot.jacobian_ee(q);
    const Twist V = random_twist(gen, 20.0, 0.02);  // 20 mm/s, 0.02 rad/s
    const JointVelocityCommand c = twist_to_joint_velocities(J, V, limits);
    ASSERT_EQ(c.status, JointSolveStatus::ok);
    EXPECT_EQ(c.damping, 0.0);
    EXPECT_DOUBLE_EQ(c.scale, 1.0);
    EXPECT_EQ(c.limiting_joint, -1);
    EXPECT_LE((J * c.qdot - V).norm(), 1e-9 * V.norm()) << q.transpose();
    // The same answer from the abs-axes Jacobian and the same twist on abs axes.
    const Pose T = robot.fk(q);
    const JointVelocityCommand c_abs =
        twist_to_joint_velocities(robot.jacobian_abs(q), ee_twist_on_abs_axes(T, V), limits);
    EXPECT_TRUE(c_abs.qdot.isApprox(c.qdot, 1e-9));
    EXPECT_NEAR(c_abs.sigma_min, c.sigma_min, 1e-9);
  }
}

TEST(TwistToJoint, ReportsSingularValuesAndManipulability) {
  std::mt19937 gen(22);
  const Kuka361 robot;
  for (int i = 0; i < 100; ++i) {
    const JointVec q = regular_q(gen, robot, 1e-3);
    const Mat6 J = robot.jacobian_abs(q);
    const JointVelocityCommand c = twist_to_joint_velocities(J, Twist::Zero(), JointVec::Ones());
    const double sigma = independent_sigma_min(weighted(J, 500.0));
    EXPECT_NEAR(weighted_sigma_min(J), sigma, 1e-9);
    // The command carries σ_min itself only when it damps; otherwise the bound ε ≤ σ_min.
    if (c.status == JointSolveStatus::near_singular) {
      EXPECT_NEAR(c.sigma_min, sigma, 1e-9);
    } else {
      EXPECT_EQ(c.sigma_min, DlsParameters{}.sigma_threshold);
      EXPECT_LE(c.sigma_min, sigma + 1e-12);
    }
    EXPECT_NEAR(c.manipulability, std::abs(J.determinant()) / (500.0 * 500.0 * 500.0),
                1e-9 * (1.0 + c.manipulability));
    EXPECT_TRUE(c.qdot.isZero(0));
  }
}

TEST(TwistToJoint, ScalesUniformlyToTheVelocityLimits) {
  std::mt19937 gen(23);
  const Kuka361 robot;
  JointVec limits;
  limits << 1.0, 1.0, 0.8, 1.0, 0.5, 1.0;
  int scaled = 0;
  for (int i = 0; i < 200; ++i) {
    const JointVec q = regular_q(gen, robot, 0.08);
    const Mat6 J = robot.jacobian_ee(q);
    const Twist V = random_twist(gen, 2000.0, 2.0);  // far beyond what 1 rad/s allows
    const JointVelocityCommand c = twist_to_joint_velocities(J, V, limits);
    ASSERT_EQ(c.status, JointSolveStatus::ok);
    EXPECT_TRUE((c.qdot.cwiseAbs().array() <= limits.array() * (1 + 1e-12)).all());
    if (c.scale < 1.0) {
      ++scaled;
      ASSERT_GE(c.limiting_joint, 0);
      EXPECT_NEAR(std::abs(c.qdot[c.limiting_joint]), limits[c.limiting_joint], 1e-12);
      // Direction kept: the robot moves along the commanded twist, only slower.
      EXPECT_LE((J * c.qdot - c.scale * V).norm(), 1e-9 * V.norm());
      // The unscaled solution is the exact one.
      const JointVelocityCommand unlimited =
          twist_to_joint_velocities(J, V, JointVec::Constant(1e9));
      EXPECT_TRUE((c.scale * unlimited.qdot).isApprox(c.qdot, 1e-12));
    }
  }
  EXPECT_GT(scaled, 150);
}

TEST(TwistToJoint, DampedSolutionMinimisesTheDampedCost) {
  // Near a singularity the DLS answer minimises ‖W(J·q̇ − V)‖² + λ²‖q̇‖², i.e.
  // (WJ)ᵀ(WJ·q̇ − WV) + λ²·q̇ = 0: checked here without the SVD.
  const Kuka361 robot;
  std::mt19937 gen(24);
  for (double q5 : {0.0, 1e-4, 0.01, 0.03}) {
    JointVec q;
    q << 0.3, 0.4, 1.0, -0.2, q5, 0.5;
    const Mat6 J = robot.jacobian_ee(q);
    const Twist V = random_twist(gen, 10.0, 0.05);
    const JointVelocityCommand c = twist_to_joint_velocities(J, V, JointVec::Constant(1e9));
    ASSERT_EQ(c.status, JointSolveStatus::near_singular) << q5;
    EXPECT_GT(c.damping, 0.0);
    const Mat6 WJ = weighted(J, 500.0);
    Twist WV = V;
    WV.head<3>() /= 500.0;
    const JointVec grad = WJ.transpose() * (WJ * c.qdot - WV) + c.damping * c.damping * c.qdot;
    EXPECT_LE(grad.norm(), 1e-12 * (1.0 + WV.norm())) << q5;
    // Bounded: each direction is amplified by at most 1/(2λ).
    EXPECT_LE(c.qdot.norm(), WV.norm() / (2 * c.damping) * (1 + 1e-9));
  }
}

TEST(TwistToJoint, DampingGrowsSmoothlyTowardsTheSingularity) {
  const Kuka361 robot;
  const DlsParameters p;
  double last_lambda = -1.0, last_sigma = 1e9;
  for (double q5 = 0.2; q5 >= 0.0; q5 -= 0.005) {
    JointVec q;
    q << 0.3, 0.4, 1.0, -0.2, q5, 0.5;
    const JointVelocityCommand c =
        twist_to_joint_velocities(robot.jacobian_ee(q), Twist::Zero(), JointVec::Ones());
    EXPECT_LE(c.sigma_min, last_sigma + 1e-12);
    EXPECT_GE(c.damping, last_lambda - 1e-15);
    const double r = c.sigma_min / p.sigma_threshold;
    const double want = c.sigma_min < p.sigma_threshold
                            ? p.max_damping * std::sqrt(1.0 - r * r)
                            : 0.0;
    EXPECT_NEAR(c.damping, want, 1e-15);
    EXPECT_EQ(c.status == JointSolveStatus::near_singular, c.sigma_min < p.sigma_threshold);
    last_lambda = c.damping;
    last_sigma = c.sigma_min;
  }
  EXPECT_NEAR(last_lambda, p.max_damping, 1e-3);  // at q5 ≈ 0 σ_min ≈ 0
}

TEST(TwistToJoint, ZeroPoseGivesAFiniteBoundedAnswer) {
  const Kuka361 robot;
  Twist V;
  V << 10, -5, 3, 0.01, 0.02, -0.01;
  const JointVelocityCommand c =
      twist_to_joint_velocities(robot.jacobian_ee(JointVec::Zero()), V, JointVec::Ones());
  EXPECT_EQ(c.status, JointSolveStatus::near_singular);
  EXPECT_TRUE(c.qdot.allFinite());
  EXPECT_NEAR(c.damping, DlsParameters{}.max_damping, 1e-6);
  EXPECT_LT(c.manipulability, 1e-12);
}

TEST(TwistToJoint, RejectsInvalidInput) {
  const Mat6 J = Kuka361().jacobian_ee(JointVec::Constant(0.5));
  Twist V = Twist::Ones();
  EXPECT_EQ(twist_to_joint_velocities(J, V, JointVec::Zero()).status,
            JointSolveStatus::invalid_input);
  Twist bad = V;
  bad[2] = NAN;
  const JointVelocityCommand c = twist_to_joint_velocities(J, bad, JointVec::Ones());
  EXPECT_EQ(c.status, JointSolveStatus::invalid_input);
  EXPECT_TRUE(c.qdot.isZero(0));
  Mat6 Jbad = J;
  Jbad(3, 3) = INFINITY;
  EXPECT_EQ(twist_to_joint_velocities(Jbad, V, JointVec::Ones()).status,
            JointSolveStatus::invalid_input);
  DlsParameters p;
  p.characteristic_length_mm = 0.0;
  EXPECT_EQ(twist_to_joint_velocities(J, V, JointVec::Ones(), p).status,
            JointSolveStatus::invalid_input);
  p = DlsParameters{};
  p.sigma_threshold = 0.0;  // no damping at all would divide by zero at a singularity
  EXPECT_EQ(twist_to_joint_velocities(J, V, JointVec::Ones(), p).status,
            JointSolveStatus::invalid_input);
  p = DlsParameters{};
  p.max_damping = NAN;
  EXPECT_EQ(twist_to_joint_velocities(J, V, JointVec::Ones(), p).status,
            JointSolveStatus::invalid_input);
  EXPECT_STREQ(to_string(JointSolveStatus::near_singular), "near_singular");
  EXPECT_STREQ(to_string(JointSolveStatus::invalid_input), "invalid_input");
  EXPECT_STREQ(to_string(JointSolveStatus::ok), "ok");
}

TEST(TaskTwist, JointVelocitiesMoveTheTaskFrameWithTheCommandedTwist) {
  // Fig. 3.4 end to end: integrate q̇ over ±dt and look at how the task frame moved in abs.
  std::mt19937 gen(25);
  const Kuka361 robot(kComradeSigns);
  for (int i = 0; i < 50; ++i) {
    const JointVec q = regular_q(gen, robot, 0.08);
    // A task frame 180 mm in front of the flange (a tool tip), turned about z, as in chapter 6;
    // it changes from sample to sample (variable task/end-effector relation).
    const Pose T_ee_tf = make_pose(rot_z(0.1 * i) * rot_x(0.2), Vec3(10.0, -5.0, 180.0));
    const Twist V_tf = random_twist(gen, 15.0, 0.05);
    const JointVelocityCommand c =
        task_twist_to_joint_velocities(robot, q, T_ee_tf, V_tf, JointVec::Ones());
    ASSERT_EQ(c.status, JointSolveStatus::ok);
    const double dt = 1e-5;
    const Pose Tp = robot.fk(q + dt * c.qdot) * T_ee_tf, Tm = robot.fk(q - dt * c.qdot) * T_ee_tf;
    const Pose T = robot.fk(q) * T_ee_tf;
    const Mat3 R_abs_tf = T.linear();
    // Velocity of the task-frame origin and angular velocity, on abs axes, by differences.
    const Vec3 v_abs = (Tp.translation() - Tm.translation()) / (2 * dt);
    const Mat3 dR = (Tp.linear() - Tm.linear()) / (2 * dt) * R_abs_tf.transpose();
    const Vec3 w_abs((dR(2, 1) - dR(1, 2)) / 2, (dR(0, 2) - dR(2, 0)) / 2, (dR(1, 0) - dR(0, 1)) / 2);
    EXPECT_TRUE((R_abs_tf.transpose() * v_abs).isApprox(V_tf.head<3>(), 1e-6));
    EXPECT_TRUE((R_abs_tf.transpose() * w_abs).isApprox(V_tf.tail<3>(), 1e-6));
  }
}

TEST(TwistToJoint, NothingAllocates) {
  const Kuka361 robot;
  JointVec q;
  q << 0.3, 0.4, 1.0, -0.2, 0.6, 0.5;
  Twist V;
  V << 10, 0, 0, 0, 0, 0.1;
  JointVelocityCommand c;
  EXPECT_NO_ALLOCATION({
    c = task_twist_to_joint_velocities(robot, q, planar_pose(0, 0, kPi / 4, 150), V,
                                       JointVec::Ones());
  });
  EXPECT_EQ(c.status, JointSolveStatus::ok);
}

}  // namespace
}  // namespace visforce::robot
