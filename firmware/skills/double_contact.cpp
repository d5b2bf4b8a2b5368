#include "skills/double_contact.hpp"

#include <cmath>

namespace visforce::skills {

namespace {
constexpr double kTiny = 1e-9;

Vec2 planar_unit(const Vec3& v) {
  Vec2 p(v.x(), v.y());
  const double n = p.norm();
  return n > kTiny ? Vec2(p / n) : Vec2(0.0, 0.0);
}
}  // namespace

// (6.4)
Result<double> omega1_up(double K_vs, double x_cam_m, const DoubleContactGeometry& g) {
  // Turning at ω (about abs z) moves B at ω·(ẑ × r_AB); its component along cam_x must close
  // the gap x^m at rate K: ω·(ẑ × r_AB)·cam_x = K·x^m.
  const double lever = perp(g.r_AB).dot(g.cam_x);
  if (std::abs(lever) < 1e-3 * (g.r_AB.norm() + kTiny) || std::abs(lever) < kTiny) return Status::ill_conditioned;
  return K_vs * x_cam_m / lever;
}

// (6.4)
double omega1_printed(double K_vs, double x_cam_m, double r_AB) { return K_vs * x_cam_m / r_AB; }

// (6.5)
Result<double> omega2_up(const Vec2& v_A, const Vec2& t_B, const DoubleContactGeometry& g) {
  const double den = cross2(perp(g.r_AB), t_B);
  if (std::abs(den) < 1e-3 * (g.r_AB.norm() + kTiny) || std::abs(den) < kTiny) return Status::ill_conditioned;
  return -cross2(v_A, t_B) / den;
}

// (6.6)
double omega2_printed(double v_x, double theta_cam, double gamma, double r_AB) {
  return -v_x * std::sin(theta_cam + gamma) / (r_AB * std::cos(theta_cam));
}

// (6.11)
Vec2 contour_tangent_abs(double theta_cam, const DoubleContactGeometry& g) {
  return -std::sin(theta_cam) * g.cam_x + std::cos(theta_cam) * g.cam_y;
}

Result<double> plane_depth_in_camera(const Pose& T_abs_cam, double plane_z_abs) {
  const Vec3 view = -T_abs_cam.linear().col(2);  // the camera looks along −z_cam
  if (std::abs(view.z()) < 1e-6) return Status::ill_conditioned;
  const double t = (plane_z_abs - T_abs_cam.translation().z()) / view.z();
  return -t;  // the point on the axis lies at z_cam = −t
}

DoubleContactGeometry geometry_at_depth(const Pose& T_abs_tf, const Pose& T_abs_cam, double depth_cam) {
  const Vec3 B = T_abs_cam * Vec3(0.0, 0.0, depth_cam);
  DoubleContactGeometry g;
  g.r_AB = Vec2(B.x() - T_abs_tf.translation().x(), B.y() - T_abs_tf.translation().y());
  g.cam_x = planar_unit(T_abs_cam.linear().col(0));
  g.cam_y = planar_unit(T_abs_cam.linear().col(1));
  return g;
}

Result<DoubleContactGeometry> geometry_from_poses(const Pose& T_abs_tf, const Pose& T_abs_cam, double plane_z_abs) {
  const auto depth = plane_depth_in_camera(T_abs_cam, plane_z_abs);
  if (!depth.ok()) return depth.error();
  return geometry_at_depth(T_abs_tf, T_abs_cam, depth.value());
}

// (6.3)
DoubleContactCommand compose_double_contact(const Twist& V_tf_cmd, double omega_vs_up, const Pose& T_abs_ee,
                                            const Pose& T_ee_tf, double dt_s) {
  const Pose T_abs_tf = T_abs_ee * T_ee_tf;
  const Mat3 R_tf_abs = T_abs_tf.linear().transpose();
  DoubleContactCommand out;
  out.V_tf_phys.head<3>() = V_tf_cmd.head<3>();
  out.V_tf_phys(3) = V_tf_cmd(3);
  out.V_tf_phys(4) = V_tf_cmd(4);
  out.V_tf_phys(5) = 0.0;  // the task frame's own z rotation moves no mass
  out.V_tf_phys.tail<3>() += R_tf_abs * Vec3(0.0, 0.0, omega_vs_up);
  out.V_ee = transform_twist(T_ee_tf, out.V_tf_phys);
  // Relation: the task frame turns at ω_tf about abs z, the end effector at ω_vs.
  const double z_tf_up = T_abs_tf.linear()(2, 2) >= 0.0 ? 1.0 : -1.0;
  const double z_ee_up = T_abs_ee.linear()(2, 2) >= 0.0 ? 1.0 : -1.0;
  const double omega_tf_up = z_tf_up * V_tf_cmd(5);
  const double delta_ee = z_ee_up * (omega_tf_up - omega_vs_up) * dt_s;  // about ee z
  out.T_ee_tf_next = T_ee_tf;
  out.T_ee_tf_next.linear() = rot_z(delta_ee) * T_ee_tf.linear();
  return out;
}

}  // namespace visforce::skills
