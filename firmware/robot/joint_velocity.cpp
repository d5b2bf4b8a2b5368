#include "robot/joint_velocity.hpp"

#include <cmath>

#include <Eigen/SVD>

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
      !(L > 0.0) || !(params.sigma_threshold >= 0.0) || !(params.max_damping >= 0.0)) {
    return out;  // invalid_input, q̇ = 0
  }

  // Weighted problem (W·J)·q̇ = W·V with W = diag(1/L·I, I).
  Mat6 WJ = J;
  WJ.topRows<3>() /= L;
  Twist WV = V;
  WV.head<3>() /= L;

  const Eigen::JacobiSVD<Mat6, Eigen::NoQRPreconditioner> svd(
      WJ, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Vec6& sigma = svd.singularValues();  // descending
  out.sigma_min = sigma[5];
  out.manipulability = sigma.prod();

  // Damping schedule on σ_min.
  double lambda2 = 0.0;
  const double eps = params.sigma_threshold;
  if (out.sigma_min < eps) {
    const double r = out.sigma_min / eps;
    lambda2 = (1.0 - r * r) * params.max_damping * params.max_damping;
  }
  out.damping = std::sqrt(lambda2);
  out.status = out.sigma_min < eps ? JointSolveStatus::near_singular : JointSolveStatus::ok;

  // q̇ = Σ σ_i / (σ_i² + λ²) · v_i · (u_iᵀ W V); an exactly zero σ with λ = 0 (possible only
  // when ε = 0) contributes nothing.
  const Vec6 uTv = svd.matrixU().transpose() * WV;
  Vec6 coeff;
  for (int i = 0; i < 6; ++i) {
    const double den = sigma[i] * sigma[i] + lambda2;
    coeff[i] = den > 0.0 ? sigma[i] / den * uTv[i] : 0.0;
  }
  JointVec qdot = svd.matrixV() * coeff;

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
