#include "partitions/contour_features.hpp"

#include <cmath>

#include "vision/camera_model.hpp"
#include "vision/contour_geometry.hpp"

namespace visforce::partitions {

namespace {
constexpr double kAxisAlignment = 0.9;  // |cos| of the angle to the optical axis (≈ 25°)

bool condition_reads_features(const tff::Condition& c) {
  for (int i = 0; i < c.count; ++i) {
    const tff::Subject s = c.items[i].subject;
    if (s == tff::Subject::feature_distance || s == tff::Subject::feature_angle) return true;
  }
  return false;
}
}  // namespace

bool uses_vision_features(const tff::SubtaskSpec& s) {
  for (const tff::DirectionSpec& d : s.dir) {
    if (d.type == tff::ControlType::vision || d.shared_vision) return true;
  }
  return end_condition_reads_features(s);
}

bool end_condition_reads_features(const tff::SubtaskSpec& s) {
  return condition_reads_features(s.until) || condition_reads_features(s.abort_if);
}

void measure_contour(const vision::ContourScan& scan, const FirmwareConfig& cfg, ContourMeasurement& out) {
  out = ContourMeasurement{};
  out.scan = static_cast<std::uint8_t>(scan.status);
  out.n_found = static_cast<std::uint8_t>(scan.n_found);
  if (!scan.ok()) return;
  out.x_p = scan.tangent.x_p;
  out.theta = scan.tangent.theta;
  out.z_cam = cfg.camera.contour_depth_mm;
  out.x_cam = vision::contour_offset_mm(cfg.camera.intrinsics, out.x_p, out.z_cam);  // (6.10)
  out.valid = std::isfinite(out.x_cam) && std::isfinite(out.theta) && out.z_cam < 0.0;
}

void contour_features(const tff::SubtaskSpec& spec, const ContourMeasurement& m, const Mat3& R_tf_cam,
                      const Vec3& p_cam_tf, VisionResult& result) {
  if (!m.valid) return;
  const double c = std::cos(m.theta), s = std::sin(m.theta);
  const Vec3 n(c, s, 0.0);  // contour normal in the camera frame, (6.11)
  const Vec3 z_in_tf = R_tf_cam.col(2);
  for (int i = 0; i < tff::kAxisCount; ++i) {
    const tff::Axis a = tff::axis_from_index(i);
    const tff::DirectionSpec& d = spec.dir[i];
    const bool wanted = d.type == tff::ControlType::vision || d.shared_vision;
    bool in_camera = d.vision.in_camera_frame;
    if (!wanted) {
      // A feature read only by a condition: take the frame the condition names.
      bool named = false;
      for (const tff::Condition* cond : {&spec.until, &spec.abort_if}) {
        for (int k = 0; k < cond->count; ++k) {
          const tff::Comparison& cmp = cond->items[k];
          if (cmp.axis == a && (cmp.subject == tff::Subject::feature_distance ||
                                cmp.subject == tff::Subject::feature_angle)) {
            named = true;
            in_camera = cmp.in_camera_frame;
          }
        }
      }
      if (!named) continue;
    }
    if (tff::is_axial(a)) {
      if (std::fabs(z_in_tf(i)) > kAxisAlignment) continue;
      // From the optical axis (or the projected task-frame origin) to the contour line.
      const double px = in_camera ? 0.0 : p_cam_tf.x();
      const double py = in_camera ? 0.0 : p_cam_tf.y();
      const Vec3 d_cam = ((m.x_cam - px) * c - py * s) * n;
      result.feature[i] = -(R_tf_cam * d_cam)(i);
    } else {
      const double sense = z_in_tf(i - 3);
      if (std::fabs(sense) < kAxisAlignment) continue;
      result.feature[i] = -(sense > 0.0 ? 1.0 : -1.0) * m.theta;
    }
    result.feature_valid[i] = std::isfinite(result.feature[i]);
  }
}

PathEntry offset_contour_entry(const ContourMeasurement& m, const FirmwareConfig& cfg, const Pose& T_abs_ee,
                               const Pose& T_ee_tf, const Wrench& W_tf) {
  PathEntry e;
  if (!m.valid || !(cfg.camera.stiffness_n_mm > 0.0)) return e;
  const double r_t = cfg.vision.object_side == ObjectSide::left ? cfg.tool.radius_mm : -cfg.tool.radius_mm;
  const Pose T_cam_c = vision::contour_frame(m.x_cam, m.theta, m.z_cam);                     // (6.11)
  const Pose T_cam_oc = vision::offset_contour(T_cam_c, r_t);                                // (6.12)
  const Pose T_abs_oc = vision::absolute_offset_contour(T_abs_ee, cfg.camera.T_ee_cam, T_cam_oc);  // (6.13)
  const Mat3 R_abs_tf = T_abs_ee.linear() * T_ee_tf.linear();
  const Vec3 F_abs = R_abs_tf * W_tf.head<3>();
  const Vec3 p = T_abs_oc.translation() + F_abs / cfg.camera.stiffness_n_mm;  // (6.14)
  Vec3 t = T_abs_oc.linear().col(1);  // the contour frame's y axis: the tangent
  if (t.dot(R_abs_tf.col(0)) < 0.0) t = -t;
  e.valid = p.allFinite();
  e.x = p.x();
  e.y = p.y();
  e.theta = std::atan2(t.y(), t.x());
  return e;
}

}  // namespace visforce::partitions
