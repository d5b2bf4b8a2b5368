#pragma once
// Fixed-size Eigen aliases used throughout the core. Units follow the book: mm, N, N·mm, rad, s.
// Only fixed-size types exist here; firmware/ never uses Eigen::Dynamic.

#include <cstdint>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace visforce {

using Vec2 = Eigen::Matrix<double, 2, 1>;
using Vec3 = Eigen::Matrix<double, 3, 1>;
using Vec4 = Eigen::Matrix<double, 4, 1>;
using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat2 = Eigen::Matrix<double, 2, 2>;
using Mat3 = Eigen::Matrix<double, 3, 3>;
using Mat4 = Eigen::Matrix<double, 4, 4>;
using Mat6 = Eigen::Matrix<double, 6, 6>;

/// Joint-space vector of the six-axis KUKA361 (rad, rad/s or V depending on context).
using JointVec = Eigen::Matrix<double, 6, 1>;

/// Twist [v_x v_y v_z ω_x ω_y ω_z]' (mm/s, rad/s), expressed in the frame its name says (A.7).
using Twist = Vec6;
/// Wrench [F_x F_y F_z M_x M_y M_z]' (N, N·mm), expressed in the frame its name says (A.13).
using Wrench = Vec6;

/// Time stamps are microseconds of a monotonic clock handed in by the HAL.
using TimeUs = std::int64_t;

}  // namespace visforce
