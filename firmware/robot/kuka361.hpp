#pragma once
// KUKA IR 361 kinematics (book Appendix A.3): the Denavit-Hartenberg model of Table A.1 with the
// double-angled wrist split into frames 5a and 5b, forward kinematics (A.16)-(A.17) and the
// geometric Jacobian.
//
// Joint values. The model's own joint values are those of Table A.1 ("DH joints"). A robot
// controller may count some joints the other way round; `JointSigns` s relates the two:
// q_dh = s ∘ q (element-wise, s_i = ±1). Every function here takes and returns the controller's
// q (and q̇) and applies s itself, so callers never see DH joints. See docs/kinematics.md.
//
// Twists are [v; ω] with v the velocity of the end-effector origin (mm/s, rad/s), as everywhere
// in the core (core/frames.hpp): J_ee gives the twist expressed in ee, J_abs the same twist
// (same reference point) on the axes of abs.

#include <array>
#include <cstdint>

#include "core/frames.hpp"
#include "core/types.hpp"
#include "core/units.hpp"

namespace visforce::robot {

inline constexpr int kJoints = 6;

/// One DH step (A.16): θ = joint_factor · q_dh[joint] + theta_offset.
struct DhStep {
  double alpha;         ///< rad, about x_i
  double a;             ///< mm, along x_i
  double d;             ///< mm, along z_{i-1}
  double theta_offset;  ///< rad, added to the joint angle
  std::uint8_t joint;   ///< index of the joint driving this step (0..5)
  double joint_factor;  ///< +1, or -1 for frame 5b, which turns opposite to 5a
};

/// Table A.1: frames 1, 2, 3, 4, 5a, 5b, 6 (ee). Distances in mm, angles in rad.
inline constexpr std::array<DhStep, 7> kKuka361Dh = {{
    {-kPi / 2, 0.0, 1020.0, 0.0, 0, +1.0},
    {0.0, 480.0, 0.0, -kPi / 2, 1, +1.0},
    {kPi / 2, 0.0, 0.0, kPi / 2, 2, +1.0},
    {kPi / 6, 0.0, 645.0, kPi / 2, 3, +1.0},
    {-kPi / 3, 0.0, 0.0, 0.0, 4, +1.0},  // 5a
    {kPi / 6, 0.0, 0.0, 0.0, 4, -1.0},   // 5b
    {0.0, 0.0, 120.0, -kPi / 2, 5, +1.0},
}};

inline constexpr int kDhSteps = static_cast<int>(kKuka361Dh.size());

/// Sign of each joint between the controller's joint values and Table A.1: q_dh = s ∘ q.
using JointSigns = std::array<double, kJoints>;

/// Table A.1 as it stands (the default).
inline constexpr JointSigns kDhSigns = {1, 1, 1, 1, 1, 1};
/// The book's practical note to Table A.1: with (q4, q5, q6) inverted the model gives the same
/// robot position as the original COMRADE controller for the same joint values.
inline constexpr JointSigns kComradeSigns = {1, 1, 1, -1, -1, -1};
/// The hardware sign vector of the OROCOS KUKA361 driver (between its joint values and its own
/// kinematic model, which is not shown to be Table A.1; see docs/kinematics.md).
inline constexpr JointSigns kOrocosSigns = {-1, 1, 1, -1, 1, -1};

namespace detail {
/// cos/sin of each step's α and θ offset, computed once per model object.
struct DhConstants {
  std::array<double, kDhSteps> cos_alpha{}, sin_alpha{}, cos_offset{}, sin_offset{};
};
}  // namespace detail

/// Joint range and velocity limits in the controller's joint convention (rad, rad/s).
struct JointLimits {
  JointVec q_min;
  JointVec q_max;
  JointVec qdot_max;
  JointVec qddot_max;  ///< rad/s²: what the drives can accelerate (planning only; not checked)
};

/// Conservative limits chosen for this port (no joint ranges of the KU Leuven robot were
/// published; docs/kinematics.md gives the reasoning). Velocity: 1 rad/s per joint, as in the
/// OROCOS configuration of the KU Leuven robot. Acceleration: 3 rad/s² (axes 1-3), 6 rad/s²
/// (wrist), the drive model of docs/emulator.md (the book gives none).
JointLimits kuka361_default_limits();

/// Index of the first joint outside [q_min, q_max] (or not finite), or -1 when all are inside.
int first_joint_out_of_range(const JointVec& q, const JointLimits& limits);

/// Poses of all DH frames in abs: [0] = abs (identity), [1..4] = frames 1..4, [5] = 5a,
/// [6] = 5b, [7] = 6 = ee.
using DhFrames = std::array<Pose, kDhSteps + 1>;

/// Pose and Jacobians of one configuration, computed in one pass.
struct Kinematics {
  Pose T_abs_ee;
  Mat6 J_abs;  ///< [v_ee; ω] on abs axes = J_abs · q̇
  Mat6 J_ee;   ///< [v_ee; ω] on ee axes = J_ee · q̇
};

class Kuka361 {
 public:
  explicit Kuka361(const JointSigns& signs = kDhSigns);

  const JointSigns& joint_signs() const { return signs_; }

  /// Joint values of Table A.1 for the controller's q: q_dh = s ∘ q.
  JointVec dh_joints(const JointVec& q) const;

  /// Forward kinematics: the pose of the end effector in abs, T_abs_ee. (A.16)-(A.17)
  Pose fk(const JointVec& q) const;

  /// All DH frames in abs. (A.16)-(A.17)
  void dh_frames(const JointVec& q, DhFrames& T_abs_i) const;

  /// Geometric Jacobian on abs axes, reference point the ee origin: [v_ee; ω]_abs = J · q̇.
  Mat6 jacobian_abs(const JointVec& q) const;

  /// Geometric Jacobian in ee: V_ee = J · q̇ (the twist of core/frames.hpp, expressed in ee).
  Mat6 jacobian_ee(const JointVec& q) const;

  /// T_abs_ee, J_abs and J_ee together (cheaper than the three calls).
  Kinematics kinematics(const JointVec& q) const;

 private:
  JointSigns signs_;
  detail::DhConstants trig_;
};

}  // namespace visforce::robot
