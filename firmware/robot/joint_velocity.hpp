#pragma once
// From a commanded twist to joint velocities (book §3.1.3, Fig. 3.4): the task-frame twist is
// re-expressed at the end effector with the velocity screw transform (A.9), then mapped to joint
// velocities through the inverse of the geometric Jacobian.
//
// The inverse is a damped least-squares (DLS) solve on a weighted Jacobian, so that the result
// stays bounded near singularities, followed by a uniform scaling that keeps every joint within
// its velocity limit while keeping the direction of the twist. The schedule and the weighting are
// in docs/kinematics.md.

#include <cstdint>

#include "core/frames.hpp"
#include "core/types.hpp"
#include "robot/kuka361.hpp"

namespace visforce::robot {

struct DlsParameters {
  /// Length L (mm) dividing the translational rows, W = diag(1/L, 1/L, 1/L, 1, 1, 1), so that the
  /// singular values of W·J are dimensionless (1 mm/s at the tip ~ 1/L rad/s).
  double characteristic_length_mm = 500.0;
  /// ε > 0: damping starts when the smallest singular value σ_min of W·J drops below this.
  double sigma_threshold = 0.04;
  /// λ_max > 0: damping at σ_min = 0. λ² = (1 − (σ_min/ε)²)·λ_max² for σ_min < ε, else 0.
  double max_damping = 0.04;
};

enum class JointSolveStatus : std::uint8_t {
  ok = 0,         ///< exact solve (J·q̇ equals the commanded twist, up to the scale factor)
  near_singular,  ///< σ_min < ε: damped; J·q̇ approximates the twist, directions near-lost
  invalid_input,  ///< non-finite Jacobian or twist, a velocity limit ≤ 0 or bad parameters: q̇ = 0
};

const char* to_string(JointSolveStatus s);

struct JointVelocityCommand {
  JointVec qdot = JointVec::Zero();  ///< rad/s, controller joint convention
  /// Factor in (0, 1] applied to all joints so that |q̇_j| ≤ q̇_max_j; 1 when no limit was hit.
  double scale = 1.0;
  int limiting_joint = -1;        ///< joint that set the scale, −1 when scale = 1
  double damping = 0.0;           ///< λ used (0 when well conditioned)
  /// Smallest singular value σ_min of W·J when damped (status near_singular). When well
  /// conditioned (status ok) the solver only proves σ_min ≥ ε and reports ε, a lower bound;
  /// weighted_sigma_min() gives the value.
  double sigma_min = 0.0;
  double manipulability = 0.0;    ///< ∏ σ_i(W·J) = |det J| / L³ (dimensionless)
  JointSolveStatus status = JointSolveStatus::invalid_input;
};

/// σ_min of W·J (W = diag(1/L·I, I)) by a symmetric eigenvalue solve: a diagnostic, about ten
/// times the cost of a well-conditioned solve. 0 for non-finite J or invalid parameters.
double weighted_sigma_min(const Mat6& J, const DlsParameters& params = {});

/// q̇ for the twist V = J·q̇: DLS on W·J, then uniform scaling to qdot_max. J and V may be in any
/// one frame (J_ee with V_ee, or J_abs with the twist on abs axes); the singular values, and so
/// the damping, are the same in both.
JointVelocityCommand twist_to_joint_velocities(const Mat6& J, const Twist& V,
                                               const JointVec& qdot_max,
                                               const DlsParameters& params = {});

/// The end-effector twist V_ee (at the ee origin, on ee axes) of the motion whose twist in the
/// task frame is V_tf, for the current task-frame pose T_ee_tf (it may vary from cycle to cycle,
/// §6.4.1 footnote 3). (A.9)
inline Twist task_twist_to_ee(const Pose& T_ee_tf, const Twist& V_tf) {
  return transform_twist(T_ee_tf, V_tf);
}

/// The same twist on the axes of abs, still at the ee origin: Fig. 3.4's "absolute end-effector
/// velocities", the input of J_abs.
Twist ee_twist_on_abs_axes(const Pose& T_abs_ee, const Twist& V_ee);

/// Fig. 3.4 in one call: V_tf → V_ee (A.9) → q̇ with J_ee(q).
JointVelocityCommand task_twist_to_joint_velocities(const Kuka361& robot, const JointVec& q,
                                                    const Pose& T_ee_tf, const Twist& V_tf,
                                                    const JointVec& qdot_max,
                                                    const DlsParameters& params = {});

}  // namespace visforce::robot
