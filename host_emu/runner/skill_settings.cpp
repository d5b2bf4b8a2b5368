#include "runner/skill_settings.hpp"

#include <cmath>
#include <cstdint>
#include <functional>

#include "runner/scenario.hpp"
#include "skills/registry.hpp"

namespace visforce::emu {

namespace {

struct Field {
  const char* key;
  std::function<void(skills::SkillParameters&, double)> set;
};

template <class T>
Field field(const char* key, T skills::SkillParameters::*member) {
  return {key, [member](skills::SkillParameters& p, double v) { p.*member = static_cast<T>(v); }};
}

template <class S, class T>
Field nested(const char* key, S skills::SkillParameters::*group, T S::*member) {
  return {key, [group, member](skills::SkillParameters& p, double v) {
            if constexpr (std::is_same_v<T, bool>) {
              (p.*group).*member = v != 0.0;
            } else {
              (p.*group).*member = static_cast<T>(v);
            }
          }};
}

const std::vector<Field>& fields() {
  using P = skills::SkillParameters;
  static const std::vector<Field> f = {
      nested("contour_control.K_vs", &P::contour_control, &skills::ContourControlConfig::K_vs),
      nested("contour_control.use_omega2", &P::contour_control, &skills::ContourControlConfig::use_omega2),
      nested("contour_control.max_vision_age_us", &P::contour_control, &skills::ContourControlConfig::max_vision_age_us),
      nested("contour_control.max_omega_vs", &P::contour_control, &skills::ContourControlConfig::max_omega_vs),
      field("curvature_m", &P::curvature_m),
      field("curvature_window_mm", &P::curvature_window_mm),
      nested("cruise.station_mm", &P::cruise, &skills::CruiseParameters::station_mm),
      nested("cruise.kappa_window_mm", &P::cruise, &skills::CruiseParameters::kappa_window_mm),
      nested("cruise.speed_share", &P::cruise, &skills::CruiseParameters::speed_share),
      nested("cruise.accel_share", &P::cruise, &skills::CruiseParameters::accel_share),
      nested("cruise.force_share", &P::cruise, &skills::CruiseParameters::force_share),
      nested("cruise.feedforward_residual", &P::cruise, &skills::CruiseParameters::feedforward_residual),
      nested("cruise.max_accel", &P::cruise, &skills::CruiseParameters::max_accel),
      nested("cruise.force_bound_share", &P::cruise, &skills::CruiseParameters::force_bound_share),
      nested("curvature.tls_angle_scale", &P::curvature, &vision::CurvatureConfig::tls_angle_scale),
      {"compliance_in_feedforward", [](P& p, double v) { p.compliance_in_feedforward = v != 0.0; }},
      field("max_log_x_cam_mm", &P::max_log_x_cam_mm),
      field("search_step_mm", &P::search_step_mm),
      nested("corner.v_normal", &P::corner, &skills::CornerPlannerConfig::v_normal),
      nested("corner.v_corner", &P::corner, &skills::CornerPlannerConfig::v_corner),
      nested("corner.v_centre_limit", &P::corner, &skills::CornerPlannerConfig::v_centre_limit),
      nested("corner.a_slow_down", &P::corner, &skills::CornerPlannerConfig::a_slow_down),
      nested("corner.a_speed_up", &P::corner, &skills::CornerPlannerConfig::a_speed_up),
      nested("corner.r_t", &P::corner, &skills::CornerPlannerConfig::r_t),
      nested("corner.k_tool", &P::corner, &skills::CornerPlannerConfig::k_tool),
      nested("corner.turn_done_tolerance", &P::corner, &skills::CornerPlannerConfig::turn_done_tolerance),
      nested("corner.fast_turn", &P::corner, &skills::CornerPlannerConfig::fast_turn),
      nested("corner.curve_turn_rate", &P::corner, &skills::CornerPlannerConfig::curve_turn_rate),
      {"corner.adaptive_speed", [](P& p, double v) { p.corner.adaptive_speed = v != 0.0; }},
      nested("corner.cruise_speed_up", &P::corner, &skills::CornerPlannerConfig::cruise_speed_up),
      nested("corner.v_inside", &P::corner, &skills::CornerPlannerConfig::v_inside),
      nested("corner.inside_turn_rate", &P::corner, &skills::CornerPlannerConfig::inside_turn_rate),
      nested("corner.inside_block_ratio", &P::corner, &skills::CornerPlannerConfig::inside_block_ratio),
      nested("corner_vision.refine_max_x_cam_mm", &P::corner_vision, &skills::CornerVisionConfig::refine_max_x_cam_mm),
      nested("corner_vision.look_ahead_rows", &P::corner_vision, &skills::CornerVisionConfig::look_ahead_rows),
      nested("alignment.x_w", &P::alignment, &skills::AlignmentConfig::x_w),
      nested("alignment.z_d", &P::alignment, &skills::AlignmentConfig::z_d),
      nested("alignment.K_xy", &P::alignment, &skills::AlignmentConfig::K_xy),
      nested("alignment.K_rz", &P::alignment, &skills::AlignmentConfig::K_rz),
      nested("alignment.K_tilt", &P::alignment, &skills::AlignmentConfig::K_tilt),
      nested("alignment.edge_window", &P::alignment, &skills::AlignmentConfig::edge_window),
      {"alignment.isef_edges", [](P& p, double v) { p.alignment.isef_edges = v != 0.0; }},
      nested("alignment.K_z", &P::alignment, &skills::AlignmentConfig::K_z),
      nested("alignment.tilt_sign_x", &P::alignment, &skills::AlignmentConfig::tilt_sign_x),
      nested("alignment.tilt_sign_y", &P::alignment, &skills::AlignmentConfig::tilt_sign_y),
      nested("alignment.rz_sign", &P::alignment, &skills::AlignmentConfig::rz_sign),
      nested("alignment.average_samples", &P::alignment, &skills::AlignmentConfig::average_samples),
      nested("alignment.centre_px", &P::alignment, &skills::AlignmentConfig::centre_px),
      nested("alignment.angle_rad", &P::alignment, &skills::AlignmentConfig::angle_rad),
      nested("alignment.tilt_rad", &P::alignment, &skills::AlignmentConfig::tilt_rad),
      nested("alignment.depth_mm", &P::alignment, &skills::AlignmentConfig::depth_mm),
      nested("alignment.hold_samples", &P::alignment, &skills::AlignmentConfig::hold_samples),
      nested("alignment.omega_search", &P::alignment, &skills::AlignmentConfig::omega_search),
      nested("alignment.delta_h_px", &P::alignment, &skills::AlignmentConfig::delta_h_px),
      nested("guarded.K_f", &P::guarded, &skills::GuardedApproachConfig::K_f),
      nested("guarded.k_inv", &P::guarded, &skills::GuardedApproachConfig::k_inv),
      nested("guarded.F_d", &P::guarded, &skills::GuardedApproachConfig::F_d),
      nested("guarded.K_vs", &P::guarded, &skills::GuardedApproachConfig::K_vs),
      nested("guarded.v_vs_max", &P::guarded, &skills::GuardedApproachConfig::v_vs_max),
      nested("edge.distance_sign", &P::edge, &skills::EdgeFeatureConfig::distance_sign),
      nested("edge.angle_sign", &P::edge, &skills::EdgeFeatureConfig::angle_sign),
      nested("edge.offset_mm", &P::edge, &skills::EdgeFeatureConfig::offset_mm),
  };
  return f;
}

}  // namespace

std::vector<std::string> skill_setting_keys() {
  std::vector<std::string> keys;
  for (const Field& f : fields()) keys.emplace_back(f.key);
  return keys;
}

void apply_skill_settings(const std::vector<std::pair<std::string, double>>& settings, const std::string& origin) {
  skills::SkillParameters p{};
  for (const auto& [key, value] : settings) {
    bool found = false;
    for (const Field& f : fields()) {
      if (key == f.key) {
        f.set(p, value);
        found = true;
      }
    }
    if (!found) throw ScenarioError(origin + ": unknown skill parameter 'firmware.skills." + key + "'");
  }
  skills::skill_parameters() = p;
}

}  // namespace visforce::emu
