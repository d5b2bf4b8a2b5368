#pragma once
// Double contact control of planar contour following (§6.4.1, (6.1)-(6.7)): the tool (point A,
// the task frame origin) keeps a force-controlled contact and moves along the contour; the
// camera's optical axis (point B, at r_AB from A) is kept over the contour by rotating the end
// effector about its z axis (the tool axis) with ω1 + ω2; the task frame is kept tangent by
// tracking on velocities with feedforward (shared control p3), and its relation to the end
// effector is redefined by the end-effector rotation so that its orientation in abs does not
// depend on the camera's motion (§6.4.1 footnote 3).
//
// The laws are written in the contour plane with abs axes, so any mounting works: the printed
// (6.4)/(6.6) are the special case of a camera whose y axis points from A to B (ahead) and whose
// z axis points up, with the end effector's z axis pointing down. Rotation rates `omega_up` are
// about abs z (up, counter-clockwise seen from above).

#include "core/frames.hpp"
#include "core/status.hpp"
#include "core/types.hpp"

namespace visforce::skills {

/// 2-D cross product a × b = a_x b_y − a_y b_x.
inline double cross2(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }
/// ẑ × a for a vector a in the plane: a rotated by +90°.
inline Vec2 perp(const Vec2& a) { return {-a.y(), a.x()}; }

/// Geometry of the double contact at one instant, in the plane (abs axes).
struct DoubleContactGeometry {
  Vec2 r_AB = Vec2(0.0, 55.0);    ///< from the tool centre A to the optical axis point B (mm)
  Vec2 cam_x = Vec2(1.0, 0.0);    ///< unit: the camera x axis projected on the plane
  Vec2 cam_y = Vec2(0.0, 1.0);    ///< unit: the camera y axis projected on the plane
};

/// (6.4) in plane terms: the end-effector rotation (about abs z) that moves B towards the
/// contour seen at ^c_cam x^m along the camera x axis, with gain K^vs:
/// ω1 = K·x^m / ((ẑ × r_AB) · cam_x). `ill_conditioned` when r_AB is (nearly) parallel to cam_x
/// (turning the end effector does not move B across the contour). (6.4)
Result<double> omega1_up(double K_vs, double x_cam_m, const DoubleContactGeometry& g);

/// The printed (6.4): ω1 = K^vs·x^m / r_AB about the end effector's z axis (down).
double omega1_printed(double K_vs, double x_cam_m, double r_AB);

/// (6.5) solved exactly in the plane: the rotation ω2 (about abs z) for which
/// ω2 ẑ × r_AB + v_A is parallel to the contour tangent t_B at B:
/// ω2 = −(v_A × t_B) / ((ẑ × r_AB) × t_B). `ill_conditioned` when the denominator vanishes
/// (the contour at B runs along r_AB's normal... i.e. B cannot slide along it). (6.5)
Result<double> omega2_up(const Vec2& v_A, const Vec2& t_B, const DoubleContactGeometry& g);

/// The printed (6.6) about the end effector's z axis (down): ω2 ≅ −v·sin(θ + γ)/(r_AB·cos θ),
/// θ = ^c_cam θ^m (counter-clockwise from the image's y axis), γ the angle from v_A to the camera
/// y axis (clockwise from cam y to v_A, in the image seen from the camera). (6.6)
double omega2_printed(double v_x, double theta_cam, double gamma, double r_AB);

/// Tangent of the contour at B in abs (plane) for a contour angle θ measured in the image
/// (counter-clockwise from cam y, (6.11)): the contour frame's y axis (−sin θ, cos θ) in camera
/// coordinates, mapped through the camera axes. Sign: along +cam y for θ = 0.
Vec2 contour_tangent_abs(double theta_cam, const DoubleContactGeometry& g);

/// Plane geometry of the double contact from the poses: A = origin of T_abs_tf, B = the optical
/// axis (camera −z) meeting the plane z = plane_z_abs. `ill_conditioned` when the optical axis
/// is (nearly) parallel to the plane.
Result<DoubleContactGeometry> geometry_from_poses(const Pose& T_abs_tf, const Pose& T_abs_cam, double plane_z_abs);

/// The same with B on the optical axis at the camera-frame depth `depth_cam` (< 0).
DoubleContactGeometry geometry_at_depth(const Pose& T_abs_tf, const Pose& T_abs_cam, double depth_cam);

/// Depth of the plane z = plane_z_abs along the optical axis, in camera coordinates (< 0 in
/// front of the camera): the ^c_cam z of (6.10). `ill_conditioned` as above.
Result<double> plane_depth_in_camera(const Pose& T_abs_cam, double plane_z_abs);

/// Per control cycle: from the hybrid controller's task-frame twist (V_tf_cmd, whose ω_z is the
/// tracking + feedforward rotation of the task frame, (6.7) + (6.20)) and the end-effector
/// rotation for visual servoing ω_vs (ω1 + ω2, about abs z), the physical twist and the new
/// task/end-effector relation.
struct DoubleContactCommand {
  Twist V_tf_phys = Twist::Zero();  ///< the twist to execute, at the tf origin, on tf axes
  Twist V_ee = Twist::Zero();       ///< the same motion at the ee origin on ee axes
  Pose T_ee_tf_next = Pose::Identity();  ///< relation after one period dt
};

/// (6.3): the end effector turns at ω_vs about its z axis (physical motion); the task frame
/// turns at V_tf_cmd(5) about its own z axis with respect to abs (no mass moves) and the
/// relation absorbs −ω_vs (footnote 3 of §6.4.1). Both z axes must be parallel to abs z (up or
/// down); the tool centre lies on the end effector's z axis. (6.3)
DoubleContactCommand compose_double_contact(const Twist& V_tf_cmd, double omega_vs_up, const Pose& T_abs_ee,
                                            const Pose& T_ee_tf, double dt_s);

}  // namespace visforce::skills
