#include "robot/joint_velocity.hpp"

#include <cmath>
#include <utility>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

namespace visforce::robot {

const char* to_string(JointSolveStatus s) {
  switch (s) {
    case JointSolveStatus::ok: return "ok";
    case JointSolveStatus::near_singular: return "near_singular";
    case JointSolveStatus::invalid_input: return "invalid_input";
  }
  return "unknown_joint_solve_status";
}

namespace {

// M = (WJ)(WJ)ᵀ.
Mat6 gram_rows(const Mat6& A) {
  Mat6 M;
  M.noalias() = A * A.transpose();
  return M;
}

// Whether the symmetric A − shift·I is positive definite: every pivot of its LDLᵀ factorisation
// is positive (Sylvester's criterion). About 60 multiplications, no square root.
bool positive_definite_shifted(const Mat6& A, double shift) {
  double L[kJoints][kJoints];
  double d[kJoints];
  for (int j = 0; j < kJoints; ++j) {
    double v[kJoints];
    double dj = A(j, j) - shift;
    for (int k = 0; k < j; ++k) {
      v[k] = L[j][k] * d[k];
      dj -= L[j][k] * v[k];
    }
    if (!(dj > 0.0)) return false;
    d[j] = dj;
    const double inv = 1.0 / dj;
    for (int i = j + 1; i < kJoints; ++i) {
      double s = A(i, j);
      for (int k = 0; k < j; ++k) s -= L[i][k] * v[k];
      L[i][j] = s * inv;
    }
  }
  return true;
}

// x = A⁻¹·b by Gaussian elimination with partial pivoting (the same method as
// Eigen::PartialPivLU, without its blocking); det = det(A). A and b are copies, worked in place.
Vec6 solve_partial_pivot(Mat6 A, Vec6 b, double& det) {
  det = 1.0;
  for (int k = 0; k < kJoints; ++k) {
    int p = k;
    double best = std::abs(A(k, k));
    for (int i = k + 1; i < kJoints; ++i) {
      const double a = std::abs(A(i, k));
      if (a > best) {
        best = a;
        p = i;
      }
    }
    if (p != k) {
      A.row(p).swap(A.row(k));
      std::swap(b[p], b[k]);
      det = -det;
    }
    const double pivot = A(k, k);
    det *= pivot;
    if (pivot == 0.0) continue;  // singular: the result is non-finite and rejected by the caller
    const double inv = 1.0 / pivot;
    for (int i = k + 1; i < kJoints; ++i) A(i, k) *= inv;  // the multipliers
    for (int c = k + 1; c < kJoints; ++c) {                 // column by column (contiguous)
      const double a = A(k, c);
      for (int i = k + 1; i < kJoints; ++i) A(i, c) -= A(i, k) * a;
    }
    for (int i = k + 1; i < kJoints; ++i) b[i] -= A(i, k) * b[k];
  }
  Vec6 x;
  for (int i = kJoints - 1; i >= 0; --i) {
    double s = b[i];
    for (int c = i + 1; c < kJoints; ++c) s -= A(i, c) * x[c];
    x[i] = s / A(i, i);
  }
  return x;
}

bool valid_parameters(const DlsParameters& p) {
  return p.characteristic_length_mm > 0.0 && p.sigma_threshold > 0.0 && p.max_damping > 0.0 &&
         std::isfinite(p.characteristic_length_mm) && std::isfinite(p.sigma_threshold) &&
         std::isfinite(p.max_damping);
}

Mat6 weighted_jacobian(const Mat6& J, double L) {
  Mat6 WJ = J;
  WJ.topRows<3>() /= L;
  return WJ;
}

// σ_i² of W·J, ascending: the eigenvalues of M = (WJ)(WJ)ᵀ (values only; zero when the solver
// does not converge, which reads as singular).
Vec6 squared_singular_values(const Mat6& M) {
  const Eigen::SelfAdjointEigenSolver<Mat6> eig(M, Eigen::EigenvaluesOnly);
  return eig.info() == Eigen::Success ? Vec6(eig.eigenvalues().cwiseMax(0.0)) : Vec6::Zero();
}

}  // namespace

double weighted_sigma_min(const Mat6& J, const DlsParameters& params) {
  if (!J.allFinite() || !valid_parameters(params)) return 0.0;
  return std::sqrt(squared_singular_values(gram_rows(weighted_jacobian(J, params.characteristic_length_mm)))[0]);
}

JointVelocityCommand twist_to_joint_velocities(const Mat6& J, const Twist& V,
                                               const JointVec& qdot_max,
                                               const DlsParameters& params) {
  JointVelocityCommand out;
  const double L = params.characteristic_length_mm;
  if (!V.allFinite() || !qdot_max.allFinite() || !(qdot_max.minCoeff() > 0.0) ||
      !valid_parameters(params)) {
    return out;  // invalid_input, q̇ = 0
  }

  // Weighted problem (W·J)·q̇ = W·V with W = diag(1/L·I, I).
  const Mat6 WJ = weighted_jacobian(J, L);
  Twist WV = V;
  WV.head<3>() /= L;

  // σ_i² are the eigenvalues of M = (WJ)(WJ)ᵀ. The schedule needs σ_min only below ε:
  // σ_min ≥ ε exactly when M − ε²I is positive semi-definite, which one LDLᵀ decides.
  const Mat6 M = gram_rows(WJ);
  // M(i,i) is the squared norm of row i of WJ: finite exactly when that row is (the check of J).
  if (!M.diagonal().allFinite()) return out;
  const double eps = params.sigma_threshold;

  JointVec qdot;
  if (positive_definite_shifted(M, eps * eps)) {
    // Well conditioned (σ_min ≥ ε, λ = 0): the exact solution (WJ)⁻¹·WV; |det WJ| = ∏σ_i.
    double det = 0.0;
    qdot = solve_partial_pivot(WJ, WV, det);
    out.sigma_min = eps;  // a lower bound; weighted_sigma_min() gives the value
    out.manipulability = std::abs(det);
    out.status = JointSolveStatus::ok;
  } else {
    // Damping schedule on σ_min: λ² = (1 − (σ_min/ε)²)·λ_max².
    const Vec6 sigma2 = squared_singular_values(M);  // ascending
    out.sigma_min = std::sqrt(sigma2[0]);
    out.manipulability = std::sqrt(sigma2.prod());
    const double r = out.sigma_min / eps;
    const double lambda2 = r < 1.0 ? (1.0 - r * r) * params.max_damping * params.max_damping : 0.0;
    out.damping = std::sqrt(lambda2);
    // q̇ = (WJ)ᵀ·(M + λ²I)⁻¹·WV, the minimiser of ‖WJ·q̇ − WV‖² + λ²‖q̇‖²; M + λ²I is
    // positive definite, so Cholesky applies.
    Mat6 Md = M;
    Md.diagonal().array() += lambda2;
    qdot = WJ.transpose() * Eigen::LLT<Mat6>(Md).solve(WV);
    out.status = lambda2 > 0.0 ? JointSolveStatus::near_singular : JointSolveStatus::ok;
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
