#pragma once
// Frames, rotations and screw transforms (book Appendix A.1-A.2).
//
// A pose is an Eigen isometry: `T_b_a` is the pose of frame a expressed in frame b (the book's
// ^b_a H, (A.1)); `T_b_a * p_a` maps a point from a to b (A.2); poses compose as
// `T_abs_cam = T_abs_ee * T_ee_cam`.
//
// Screw transforms take a twist or wrench of a rigid body expressed in frame a (reference point at
// a's origin, components on a's axes) to the same motion or load expressed in frame b. They are
// written with T = origin of a in b coordinates; see docs/frames.md for how this relates to the
// printed (A.9)-(A.15), whose cross-product matrix (A.10) has a sign error.

#include "core/types.hpp"

namespace visforce {

using Pose = Eigen::Isometry3d;

/// Elementary rotations about x, y, z by `angle` rad. (A.5)
Mat3 rot_x(double angle);
Mat3 rot_y(double angle);
Mat3 rot_z(double angle);

/// R = Rz(αz)·Ry(αy)·Rx(αx) from alpha = [αx, αy, αz]' (rad). (A.4), (A.6)
Mat3 rotation_from_angles(const Vec3& alpha);

/// Angles [αx, αy, αz]' with R = Rz(αz)·Ry(αy)·Rx(αx), αy in [-π/2, π/2]. At the singularity
/// |αy| = π/2 only αz ± αx is defined; αx is then reported as 0 and αz carries the rotation.
/// (A.6) inverted
Vec3 angles_from_rotation(const Mat3& R);

/// True when R is within `tolerance` of the singular configuration |αy| = π/2 of (A.6).
bool angles_singular(const Mat3& R, double tolerance = 1e-9);

/// Pose from rotation and translation. (A.1)
Pose make_pose(const Mat3& R, const Vec3& T);
/// Pose from [x y z αx αy αz]' (mm, rad), angles as in rotation_from_angles(). (A.1), (A.4)
Pose pose_from_xyz_angles(const Vec6& xyz_angles);
/// [x y z αx αy αz]' of a pose; inverse of pose_from_xyz_angles() away from the singularity.
Vec6 xyz_angles_from_pose(const Pose& T);

/// Pose of a frame rotated by `theta` about z and placed at (x, y, z): the planar frames of
/// chapters 6 and 7 ((6.11), (6.17), ...).
Pose planar_pose(double x, double y, double theta, double z = 0.0);

/// Cross-product matrix: skew(t) * x == t.cross(x). (A.10), with the sign of entry (2,3)
/// corrected (the printed matrix has +T_x there, which is not skew-symmetric).
Mat3 skew(const Vec3& t);

/// 6x6 velocity screw transform S^v taking V_a = [v; ω] (expressed in a) to V_b. With
/// R = R_b_a and T = origin of a in b: ω_b = R ω_a, v_b = R v_a + T × (R ω_a). (A.9)
Mat6 velocity_screw_transform(const Pose& T_b_a);

/// 6x6 force screw transform S^f taking W_a = [F; M] (moments about a's origin) to W_b:
/// F_b = R F_a, M_b = R M_a + T × (R F_a). (A.15)
Mat6 force_screw_transform(const Pose& T_b_a);

/// V_b from V_a without forming the 6x6 matrix. (A.11), (A.12)
Twist transform_twist(const Pose& T_b_a, const Twist& V_a);

/// W_b from W_a without forming the 6x6 matrix. (A.15)
Wrench transform_wrench(const Pose& T_b_a, const Wrench& W_a);

/// Re-expresses a free vector (velocity, force, ...) from frame a's axes in frame b's.
inline Vec3 rotate(const Pose& T_b_a, const Vec3& x_a) { return T_b_a.linear() * x_a; }

}  // namespace visforce
