#include "skills/contour_following.hpp"

#include <algorithm>
#include <cmath>

#include "path/feedforward.hpp"
#include "vision/contour_geometry.hpp"

namespace visforce::skills {

Result<double> contour_depth(double depth_mm, double plane_z_abs, const Pose& T_abs_cam) {
  if (depth_mm < 0.0) return depth_mm;
  return plane_depth_in_camera(T_abs_cam, plane_z_abs);
}

// (6.10)-(6.14)
Result<path::PlanarPose> ContourVision::contour_in_plane(double x_p, double theta_cam, const ContourImageInput& in,
                                                         bool offset) const {
  const Pose T_abs_cam = in.T_abs_ee * in.T_ee_cam;
  const auto depth = contour_depth(config.depth_mm, config.plane_z_abs, T_abs_cam);
  if (!depth.ok()) return depth.error();
  vision::ContourChainInput c;
  c.x_p = x_p;
  c.theta = theta_cam;
  c.z_cam = depth.value();
  c.r_t = offset ? config.offset_sign * config.r_t : 0.0;
  c.camera = config.camera;
  c.T_abs_ee = in.T_abs_ee;
  c.T_ee_cam = in.T_ee_cam;
  c.theta_t_abs = 0.0;
  c.F_y_t = 0.0;  // the compliance shift is applied below as a vector
  c.k_cam = config.k_cam > 0.0 ? config.k_cam : 1.0;
  const auto chain = vision::contour_chain(c);
  if (!chain.ok()) return chain.error();
  // (6.14) with the plant's contract: the camera sits F/k_cam further along the force than
  // forward kinematics says, and so does everything it measures.
  const double inv_k = config.k_cam > 0.0 ? 1.0 / config.k_cam : 0.0;
  return path::PlanarPose{chain->x_abs + in.F_abs.x() * inv_k, chain->y_abs + in.F_abs.y() * inv_k,
                          chain->theta_abs};
}

ContourVisionResult ContourVision::measure(const vision::ImageView& image, const ContourImageInput& in,
                                           path::PlanarPose& coc) {
  ContourVisionResult out;
  const Pose T_abs_cam = in.T_abs_ee * in.T_ee_cam;
  const auto depth = contour_depth(config.depth_mm, config.plane_z_abs, T_abs_cam);
  if (!depth.ok()) return out;
  out.depth_mm = depth.value();
  const vision::ContourScan scan = vision::scan_contour(image, config.scan);  // (6.8), (6.9)
  out.scan_status = scan.status;
  if (!scan.ok()) return out;
  out.x_p = scan.tangent.x_p;
  out.theta_cam = scan.tangent.theta;
  out.x_cam_mm = vision::contour_offset_mm(config.camera, scan.tangent.x_p, depth.value());  // (6.10)
  const auto p = contour_in_plane(scan.tangent.x_p, scan.tangent.theta, in, true);
  if (!p.ok()) return out;
  coc = p.value();
  out.contour_valid = true;
  return out;
}

// The largest mean curvature over m consecutive entries from `from` on: the turn of the
// logged (unwrapped) tangent over their arc length. A cheap bound for the speed, not the
// feedforward's (6.19): one subtraction per entry instead of a fit.
double ContourVision::largest_curvature(int from) const {
  const int k = config.m > 1 ? config.m - 1 : 1;
  double largest = 0.0;
  for (int i = from < 0 ? 0 : from; i + k < log_.size(); ++i) {
    const path::PathEntry& a = log_.at(i);
    const path::PathEntry& b = log_.at(i + k);
    const double ds = b.s - a.s;
    if (!(ds > 1e-6)) continue;
    const double kappa = std::abs(b.theta - a.theta) / ds;
    if (kappa > largest) largest = kappa;
  }
  return largest;
}

int ContourVision::fit_entries(double match_index) const {
  if (!(config.curvature_window_mm > 0.0) || config.m <= 5) return config.m;
  // The log's spacing around the match, over up to four entries on each side.
  const int i = static_cast<int>(match_index);
  const int a = i - 4 < 0 ? 0 : i - 4;
  const int b = i + 4 >= log_.size() ? log_.size() - 1 : i + 4;
  if (b <= a) return config.m;
  const double spacing = (log_.at(b).s - log_.at(a).s) / (b - a);
  if (!(spacing > 0.0)) return config.m;
  int m = 1 + 2 * static_cast<int>(std::lround(0.5 * config.curvature_window_mm / spacing));
  if (m < 5) m = 5;
  return m < config.m ? m : config.m;
}

// (6.15)-(6.21)
void ContourVision::match_and_feedforward(const ContourImageInput& in, ContourVisionResult& out) const {
  const Pose T_abs_tf = in.T_abs_ee * in.T_ee_tf;
  const path::PlanarPose measured = path::planar_of(T_abs_tf);                                     // (6.15)
  out.tool_actual = path::actual_tool_position(measured, in.F_abs.x(), in.F_abs.y(), config.k_inv_tool);  // (6.16)
  out.tool_predicted = path::predict_tool_pose(out.tool_actual, in.v_x, config.T_vs_s);             // (6.17)
  const auto match = path::match_position(log_, out.tool_predicted.x, out.tool_predicted.y,
                                          config.max_match_overshoot_mm);
  out.matched = match.ok();
  if (!match.ok()) {
    // The tool has not reached the log yet: all of it lies ahead.
    out.kappa_ahead = largest_curvature(0);
    return;
  }
  out.match = match.value();
  const auto c = path::curvature_at(log_, out.match.index, fit_entries(out.match.index), config.curvature);  // (6.19)
  if (!c.ok()) return;
  const double task_z_up = T_abs_tf.linear()(2, 2) >= 0.0 ? 1.0 : -1.0;
  out.kappa = c->fit.kappa;
  out.kappa_ahead = std::max(std::abs(out.kappa), largest_curvature(out.match.index));
  const double k_tool = config.k_inv_tool > 0.0 ? 1.0 / config.k_inv_tool : 0.0;
  out.kappa_ee = config.compliance_in_feedforward ? path::kappa_end_effector(out.kappa, in.F_y, k_tool, task_z_up)
                                                  : out.kappa;  // (6.21)
  out.omega_ff = path::rotation_feedforward(out.kappa_ee, in.v_x, task_z_up);  // (6.18), (6.20)
  out.feedforward_valid = std::isfinite(out.omega_ff);
}

ContourVisionResult ContourVision::step(const vision::ImageView& image, const ContourImageInput& in) {
  path::PlanarPose coc{};
  ContourVisionResult out = measure(image, in, coc);
  const Pose T_abs_tf = in.T_abs_ee * in.T_ee_tf;
  log_.tangent_sign = path::object_side(T_abs_tf.linear()(2, 2) >= 0.0 ? 1.0 : -1.0);
  if (out.contour_valid && in.log_contour && std::abs(out.x_cam_mm) <= config.max_log_x_cam_mm) {
    out.append = log_.append(coc.x, coc.y, coc.theta, in.t_us);
    out.logged = out.append == path::AppendResult::appended || out.append == path::AppendResult::dropped_oldest;
    if (out.logged) out.entry = log_.newest();
  }
  match_and_feedforward(in, out);
  return out;
}

// (6.4)-(6.6)
ContourControlOutput contour_rotation(const ContourControlConfig& cfg, const Twist& V_tf_cmd, const ContourSighting& seen,
                                      const Pose& T_abs_tf, const Pose& T_abs_cam) {
  ContourControlOutput out;
  if (seen.valid && seen.age_us <= cfg.max_vision_age_us) {
    const auto depth = contour_depth(cfg.depth_mm, cfg.plane_z_abs, T_abs_cam);
    if (depth.ok()) {
      const DoubleContactGeometry g = geometry_at_depth(T_abs_tf, T_abs_cam, depth.value());
      const auto w1 = omega1_up(cfg.K_vs, seen.x_cam_mm, g);  // (6.4)
      if (w1.ok()) out.omega1 = w1.value();
      if (cfg.use_omega2) {
        const Vec3 x_tf = T_abs_tf.linear().col(0);
        const Vec3 y_tf = T_abs_tf.linear().col(1);
        const Vec2 v_A = V_tf_cmd(0) * Vec2(x_tf.x(), x_tf.y()) + V_tf_cmd(1) * Vec2(y_tf.x(), y_tf.y());
        const auto w2 = omega2_up(v_A, contour_tangent_abs(seen.theta_cam, g), g);  // (6.5)
        if (w2.ok()) out.omega2 = w2.value();
      }
    }
  }
  double w = out.omega1 + out.omega2;
  if (w > cfg.max_omega_vs) w = cfg.max_omega_vs;
  if (w < -cfg.max_omega_vs) w = -cfg.max_omega_vs;
  out.omega_vs = w;
  return out;
}

// (6.3)-(6.6)
ContourControlOutput contour_control(const ContourControlConfig& cfg, const Twist& V_tf_cmd, const ContourSighting& seen,
                                     const Pose& T_abs_ee, const Pose& T_ee_tf, const Pose& T_ee_cam, double dt_s) {
  ContourControlOutput out = contour_rotation(cfg, V_tf_cmd, seen, T_abs_ee * T_ee_tf, T_abs_ee * T_ee_cam);
  out.command = compose_double_contact(V_tf_cmd, out.omega_vs, T_abs_ee, T_ee_tf, dt_s);  // (6.3)
  return out;
}

}  // namespace visforce::skills
