#include "robot/joint_velocity.hpp"

#include <cmath>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>

namespace visforce::robot {

const char* to_string(JointSolveStatus s) {
  switch (s) {
    case JointSolveStatus::ok: return "ok";
    case JointSolveStatus::near_singular: return "near_singular";
    case JointSolveStatus::invalid_input: return "invalid_input";
  }
  return "unknown_joint_solve_status";
}

JointVelocityCommand twist_to_joint_velocities(const Mat6& J, const Twist& V,
                                               const JointVec& qdot_max,
                                               const DlsParameters& params) {
  JointVelocityCommand out;
  const double L = params.characteristic_length_mm;
  if (!J.allFinite() || !V.allFinite() || !qdot_max.allFinite() || !(qdot_max.minCoeff() > 0.0) ||
      !(L > 0.0) || !(params.sigma_threshold > 0.0) || !(params.max_damping > 0.0) ||
      !std::isfinite(L) || !std::isfinite(params.sigma_threshold) ||
      !std::isfinite(params.max_damping)) {
    return out;  // invalid_input, q̇ = 0
  }

  // Weighted problem (W·J)·q̇ = W·V with W = diag(1/L·I, I).
  Mat6 WJ = J;
  WJ.topRows<3>() /= L;
  Twist WV = V;
  WV.head<3>() /= L;

  // σ_i² are the eigenvalues of M = (WJ)(WJ)ᵀ; only the values are needed, which is about three
  // times cheaper than an SVD of WJ.
  const Mat6 M = WJ * WJ.transpose();
  const Eigen::SelfAdjointEigenSolver<Mat6> eig(M, Eigen::EigenvaluesOnly);
  const bool converged = eig.info() == Eigen::Success;
  const Vec6 sigma2 = converged ? Vec6(eig.eigenvalues().cwiseMax(0.0)) : Vec6::Zero();  // ascending
  out.sigma_min = std::sqrt(sigma2[0]);
  out.manipulability = std::sqrt(sigma2.prod());

  // Damping schedule on σ_min.
  const double eps = params.sigma_threshold;
  double lambda2 = 0.0;
  if (out.sigma_min < eps) {
    const double r = out.sigma_min / eps;
    lambda2 = (1.0 - r * r) * params.max_damping * params.max_damping;
  }
  out.damping = std::sqrt(lambda2);

  JointVec qdot;
  if (lambda2 == 0.0) {
    // Well conditioned: the exact solution.
    qdot = Eigen::PartialPivLU<Mat6>(WJ).solve(WV);
    out.status = JointSolveStatus::ok;
  } else {
    // q̇ = (WJ)ᵀ·(M + λ²I)⁻¹·WV, the minimiser of ‖WJ·q̇ − WV‖² + λ²‖q̇‖²; M + λ²I is
    // positive definite, so Cholesky applies.
    Mat6 Md = M;
    Md.diagonal().array() += lambda2;
    qdot = WJ.transpose() * Eigen::LLT<Mat6>(Md).solve(WV);
    out.status = JointSolveStatus::near_singular;
  }
  if (!qdot.allFinite()) {
    return JointVelocityCommand{};  // cannot happen for finite input; never command NaN
  }

  // Uniform scaling: the same factor on every joint keeps the direction of J·q̇.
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

Twist ee_twist_on_abs_axes(const Pose& T_abs_ee, const Twist& V_ee) {
  const Mat3 R = T_abs_ee.linear();
  Twist V;
  V.head<3>() = R * V_ee.head<3>();
  V.tail<3>() = R * V_ee.tail<3>();
  return V;
}

// Fig. 3.4 with (A.9)
JointVelocityCommand task_twist_to_joint_velocities(const Kuka361& robot, const JointVec& q,
                                                    const Pose& T_ee_tf, const Twist& V_tf,
                                                    const JointVec& qdot_max,
                                                    const DlsParameters& params) {
  return twist_to_joint_velocities(robot.jacobian_ee(q), task_twist_to_ee(T_ee_tf, V_tf), qdot_max,
                                   params);
}

}  // namespace visforce::robot
