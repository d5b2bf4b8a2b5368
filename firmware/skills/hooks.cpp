// The skills' adapters to the partitions' hook interface (partitions/skill_hooks.hpp). Each
// adapter only translates: the laws live in the skill modules and are tested there.
#include <cmath>
#include <cstring>

#include "partitions/skill_hooks.hpp"
#include "path/feedforward.hpp"
#include "skills/corner_payload.hpp"
#include "skills/cruise_speed.hpp"
#include "skills/probe_distance.hpp"
#include "skills/registry.hpp"

namespace visforce::skills {

namespace {

using partitions::ControlContext;
using partitions::FirmwareConfig;
using partitions::SkillControlOutput;
using partitions::SkillHooks;
using partitions::SkillId;
using partitions::VisionContext;
using partitions::VisionResult;

constexpr int kThz = 5;
constexpr bool kDebugAlways = false;  // true: publish the alignment features every image (logs)

SkillParameters g_parameters{};

double task_z_up(const Pose& T_abs_tf) { return T_abs_tf.linear()(2, 2) >= 0.0 ? 1.0 : -1.0; }

template <class T>
void put_payload(VisionResult& r, const T& value) {
  static_assert(sizeof(T) <= partitions::kSkillPayloadBytes, "payload too large");
  std::memcpy(r.payload, &value, sizeof(T));
  r.payload_size = sizeof(T);
}

template <class T>
bool get_payload(const VisionResult& r, T& value) {
  if (r.payload_size != sizeof(T)) return false;
  std::memcpy(&value, r.payload, sizeof(T));
  return true;
}

/// The camera in the grabbed sub-image: the calibrated principal point moved by the window.
vision::CameraIntrinsics sub_image_camera(const FirmwareConfig& cfg, int u0, int v0) {
  vision::CameraIntrinsics c = cfg.camera.intrinsics;
  c.c_x -= u0;
  c.c_y -= v0;
  return c;
}

ContourVisionConfig contour_vision_config(const VisionContext& ctx) {
  const FirmwareConfig& cfg = *ctx.config;
  const SkillParameters& p = g_parameters;
  ContourVisionConfig c;
  c.camera = sub_image_camera(cfg, ctx.window_u0, ctx.window_v0);
  c.scan = cfg.vision.scan;
  c.scan.principal = {c.camera.c_x, c.camera.c_y};
  c.depth_mm = cfg.camera.contour_depth_mm;
  c.r_t = cfg.tool.radius_mm;
  c.offset_sign = cfg.vision.object_side == partitions::ObjectSide::left ? 1.0 : -1.0;
  c.k_cam = cfg.camera.stiffness_n_mm;
  c.k_inv_tool = cfg.tool.compliance_mm_n;
  c.m = p.curvature_m;
  c.curvature_window_mm = p.curvature_window_mm;
  c.T_vs_s = cfg.vision.rate_hz > 0.0 ? 1.0 / cfg.vision.rate_hz : 0.04;
  c.curvature = p.curvature;
  c.compliance_in_feedforward = p.compliance_in_feedforward;
  c.max_log_x_cam_mm = p.max_log_x_cam_mm;
  // A contour that bends no tighter than the tool is followed as a curve, even where its sagitta
  // over the scan lines exceeds the straight-line model's residual; tighter than that it is a
  // corner (§7.2). The tool radius in pixels at the contour's depth: r_t·f/(μ_p·|z|).
  if (c.depth_mm < 0.0 && c.camera.mu_p > 0.0) c.scan.min_curve_radius = c.r_t * c.camera.f / (c.camera.mu_p * -c.depth_mm);
  return c;
}

ContourImageInput image_input(const VisionContext& ctx) {
  ContourImageInput in;
  in.t_us = ctx.exposure_us;
  in.T_abs_ee = ctx.pose.T_abs_ee;
  in.T_ee_cam = ctx.config->camera.T_ee_cam;
  in.T_ee_tf = ctx.pose.T_ee_tf;
  const Pose T_abs_tf = ctx.pose.T_abs_ee * ctx.pose.T_ee_tf;
  const Vec3 F_abs = T_abs_tf.linear() * ctx.pose.W_tf.head<3>();
  in.F_abs = Vec2(F_abs.x(), F_abs.y());
  in.F_y = ctx.pose.W_tf(1);
  in.v_x = ctx.pose.V_tf_cmd(0);
  return in;
}

void fill_contour(const ContourVisionResult& c, double depth, VisionResult& r) {
  r.contour.valid = c.contour_valid;
  r.contour.scan = static_cast<std::uint8_t>(c.scan_status);
  r.contour.x_p = c.x_p;
  r.contour.theta = c.theta_cam;
  r.contour.x_cam = c.x_cam_mm;
  r.contour.z_cam = depth;
}

void fill_path(const ContourVisionResult& c, const path::PathLog& log, double tangent_sign, std::uint32_t& counter,
               VisionResult& r) {
  if (c.logged) {
    r.path.valid = true;
    r.path.index = counter++;
    r.path.x = c.entry.x;
    r.path.y = c.entry.y;
    // messages.hpp's convention: the tangent angle, along the direction of travel.
    r.path.theta = vision::wrap_angle(c.entry.theta + tangent_sign * 1.5707963267948966);
    r.path.s = c.entry.s;
  }
  if (c.matched) r.matched_index = static_cast<std::int32_t>(std::floor(c.match.index) + static_cast<double>(log.dropped()));
  if (c.feedforward_valid) {
    r.curvature_valid = true;
    r.curvature = c.kappa;
    r.feedforward[kThz] = c.omega_ff;
    r.feedforward_valid[kThz] = true;
  }
}

/// The task/end-effector relation across consecutive subtasks of the same variable-relation
/// skill: the partition re-seats T_ee_tf at every subtask entry, but a contour being followed
/// must keep its tangent task frame (the end effector has turned under it).
struct RelationCarry {
  bool have = false;
  TimeUs last_now_us = -1;
  Pose next_T_ee_tf = Pose::Identity();  ///< the relation the partition will hold next cycle
};

/// Rotation of T about its own z axis (the partition's update of a variable relation).
Pose turned_about_z(const Pose& T, double angle) {
  Pose out = T;
  out.linear() = T.linear() * rot_z(angle);
  return out;
}

/// ω1 + ω2 of the latest usable sighting, as the end-effector rate about the task z axis.
void end_effector_rotation(RelationCarry& carry, const ControlContext& ctx, const tff::ControllerOutput& controller,
                           bool use_omega2, SkillControlOutput& out) {
  Pose T_ee_tf = ctx.T_ee_tf;
  // (A clock that went back is a new run of the partitions, in the emulator's tests: no carry.)
  const bool continuing = ctx.entered && carry.have && ctx.now_us >= carry.last_now_us &&
                          ctx.now_us - carry.last_now_us <= static_cast<TimeUs>(1.5e6 * ctx.dt_s);
  if (continuing) {
    T_ee_tf = carry.next_T_ee_tf;
    out.set_relation = true;
    out.T_ee_tf = T_ee_tf;
  }
  const Pose T_abs_tf = ctx.T_abs_ee * T_ee_tf;
  ContourSighting seen;
  if (ctx.vision != nullptr && ctx.vision_info.usable() && ctx.vision->contour.valid) {
    seen.valid = true;
    seen.x_cam_mm = ctx.vision->contour.x_cam;
    seen.theta_cam = ctx.vision->contour.theta;
    seen.age_us = ctx.vision_info.age;
  }
  ContourControlConfig cfg = g_parameters.contour_control;
  cfg.depth_mm = ctx.config->camera.contour_depth_mm;
  cfg.use_omega2 = cfg.use_omega2 && use_omega2;
  const ContourControlOutput w =
      contour_rotation(cfg, controller.V_tf_cmd, seen, T_abs_tf, ctx.T_abs_ee * ctx.config->camera.T_ee_cam);
  out.ee_rotation = true;
  out.ee_omega_z = task_z_up(T_abs_tf) * w.omega_vs;  // about the task z axis
  // What the partition will make of the relation (control_partition.cpp: the task frame turns
  // relative to the end effector by its own θz rate minus the end effector's).
  const double rate = controller.V_tf_cmd(5) + out.V_tf_add(5) - out.ee_omega_z;
  carry.next_T_ee_tf = turned_about_z(T_ee_tf, rate * ctx.dt_s);
  carry.have = true;
  carry.last_now_us = ctx.now_us;
}

// ---------------- contour following (chapters 6 and 7) ----------------

/// Two subtasks in a row that follow the same contour (a lead-in, a change of speed) share the
/// path log: it is kept when this skill processed the previous image too (no gap of more than
/// two vision periods), and cleared otherwise.
bool continues_previous(TimeUs last_exposure_us, const VisionContext& ctx) {
  const double period_us = ctx.config->vision.rate_hz > 0.0 ? 1e6 / ctx.config->vision.rate_hz : 40'000.0;
  return last_exposure_us >= 0 && ctx.exposure_us >= last_exposure_us &&
         static_cast<double>(ctx.exposure_us - last_exposure_us) <= 2.5 * period_us;
}

/// One carry for all variable-relation skills (only one runs at a time), so that camera
/// positioning → lead-in → following hand the relation on.
RelationCarry g_relation;

/// Following a contour in contact (contour and corner following): contact must be kept (a
/// loss longer than 0.5 s trips contact_lost: the book's feedback-only runs lose it for
/// fractions of a second at most where they recover). Stale vision: the configuration's policy
/// (hold by default: the contour ahead is unseen).
void contact_following_limits(const partitions::FirmwareConfig&, const tff::SubtaskSpec&, safety::TaskLimits& limits) {
  limits.contact.required = true;
  limits.contact.min_force_n = 2.0;
  limits.contact.lost_after_us = 500'000;
}

/// Contour following also needs what vision measures: the feedforward and the camera's own
/// servoing come from it, so a run of images without the contour (black, saturated, the contour
/// lost) is stale vision.
void contour_following_limits(const partitions::FirmwareConfig& config, const tff::SubtaskSpec& spec,
                              safety::TaskLimits& limits) {
  contact_following_limits(config, spec, limits);
  limits.vision.measurement_required = true;
}


// The skill that follows unknown contours (docs/skills.md): chapter 6's contour following with
// the corners of chapter 7 (detected and taken whatever their turn, convex or concave) and the
// speed kept within what the robot can turn at. `contour_following` (the relation `variable -
// visual servoing`) and `corner_following` (§7's program) name the same skill.


struct LookAheadMemory {
  bool valid = false;
  Vec2 point = Vec2::Zero();  ///< the contour the look-ahead lines last saw (plane, abs)
};

struct CornerVisionState {
  CornerVision vision;
  std::uint32_t path_index = 0;
  CornerPayload payload{};
  TimeUs last_exposure_us = -1;
  double prev_ee_angle = 0.0;
  TimeUs prev_t = -1;
  LookAheadMemory ahead{};
};
CornerVisionState g_corner_vision;

struct CornerControlState {
  CornerPlanner planner;
  std::uint32_t seen_corner = 0, seen_refine = 0;
  CornerState last_state = CornerState::normal;
  double v_spec = 0.0;
  TimeUs last_prepare_us = -1;  ///< the planner's last cycle
  CruiseConfig cruise{};
  double force_setpoint = 0.0;  ///< F^d of the normal direction (N)
};
CornerControlState g_corner_control;

/// The adaptive cruise speed's preview (path/speed_preview.hpp) from the tool's place in the
/// log at the exposure: the predicted match (6.17) moved back by the prediction's v_x·T^vs.
void fill_preview(const CornerVision& vision, const CornerVisionResult& c, const ContourImageInput& in,
                  const VisionContext& ctx, bool adaptive, LookAheadMemory& ahead, CornerPayload& payload) {
  payload.preview_kappa = payload.preview_turn = 0;
  const ContourVisionConfig& cv = vision.pipeline().config;
  const path::PathLog& log = vision.pipeline().log();
  // The look-ahead lines lose the contour where it bends away sharply (the plate's peaks): the
  // last point they saw serves while it still lies beyond the newest logged entry.
  if (c.ahead_valid) {
    ahead.valid = true;
    ahead.point = c.ahead_contour;
  } else if (ahead.valid && !log.empty()) {
    const path::PathEntry& e = log.newest();
    const double t = e.theta + log.tangent_sign * 1.5707963267948966;  // the direction of travel
    ahead.valid = (ahead.point.x() - e.x) * std::cos(t) + (ahead.point.y() - e.y) * std::sin(t) > 1.0;
  }
  if (!adaptive || !c.contour.matched) return;
  const Pose T_abs_tf = ctx.pose.T_abs_ee * ctx.pose.T_ee_tf;
  const DoubleContactGeometry g = geometry_at_depth(T_abs_tf, ctx.T_abs_cam, c.contour.depth_mm);
  path::SpeedPreviewConfig pc;
  pc.station_mm = g_parameters.cruise.station_mm;
  pc.kappa_window_mm = g_parameters.cruise.kappa_window_mm;
  pc.r_AB_mm = g.r_AB.norm();
  pc.r_t = cv.r_t;
  pc.offset_sign = cv.offset_sign;
  const double s_tool = c.contour.match.s - in.v_x * cv.T_vs_s;
  const path::SpeedPreview pv = path::speed_preview(log, s_tool, pc, ahead.valid ? &ahead.point : nullptr);
  payload.preview_r_AB_mm = static_cast<float>(pc.r_AB_mm);
  payload.preview_x = static_cast<float>(c.contour.tool_actual.x);
  payload.preview_y = static_cast<float>(c.contour.tool_actual.y);
  payload.preview_station_mm = static_cast<float>(pv.station_mm);
  payload.preview_kappa = static_cast<std::uint8_t>(pv.n_kappa);
  payload.preview_turn = static_cast<std::uint8_t>(pv.n_turn);
  for (int i = 0; i < path::kPreviewStations; ++i) {
    payload.kappa[i] = pv.kappa[i];
    payload.ee_turn[i] = pv.ee_turn[i];
  }
}

void corner_vision_enter(void* s, const VisionContext& ctx) {
  auto& st = *static_cast<CornerVisionState*>(s);
  if (continues_previous(st.last_exposure_us, ctx)) return;
  st.vision.reset();
  st.path_index = 0;
  st.payload = {};
  st.prev_t = -1;
  st.ahead = {};
}

bool corner_vision_process(void* s, const VisionContext& ctx, VisionResult& r) {
  auto& st = *static_cast<CornerVisionState*>(s);
  if (!ctx.pose_valid) {
    r.status = partitions::VisionStatus::no_pose;
    return true;
  }
  st.vision.contour = contour_vision_config(ctx);
  st.last_exposure_us = ctx.exposure_us;
  st.vision.corner = g_parameters.corner_vision;
  st.vision.corner.look_ahead_above_mm_s = g_parameters.corner.v_centre_limit;
  const bool adaptive = ctx.spec != nullptr && ctx.spec->dir[0].adaptive;
  st.vision.corner.look_ahead_always = adaptive;
  st.vision.corner.detector.scan = st.vision.contour.scan;
  st.vision.corner.detector.object_side = st.vision.contour.offset_sign;
  const ContourImageInput in = image_input(ctx);
  // The end effector's rate about abs z from successive poses: a fast turn is not logged (§7.3).
  const double ee_angle = path::planar_of(ctx.pose.T_abs_ee).theta;
  double rate = 0.0;
  if (st.prev_t >= 0 && ctx.exposure_us > st.prev_t)
    rate = vision::wrap_angle(ee_angle - st.prev_ee_angle) / (1e-6 * static_cast<double>(ctx.exposure_us - st.prev_t));
  st.prev_ee_angle = ee_angle;
  st.prev_t = ctx.exposure_us;
  // Only the swing round a corner counts: turning with a curve the contour is measured as in
  // chapter 6 (the pose at the exposure is interpolated from the control partition's history).
  const bool fast = st.vision.corner_known() && std::abs(rate) > g_parameters.corner.fast_turn;
  // The tool has passed the corner once its task frame turned by (nearly) the corner angle from
  // the direction of travel along the edge before it (measured, not the task frame's heading at
  // the detection, which may still be settling after an earlier corner).
  const Pose T_abs_tf = ctx.pose.T_abs_ee * ctx.pose.T_ee_tf;
  const double tf_angle = path::planar_of(T_abs_tf).theta;
  const double travel_before = st.payload.theta_before + path::object_side(task_z_up(T_abs_tf)) * 1.5707963267948966;
  const bool passed = st.vision.corner_pending() &&
                      std::abs(vision::wrap_angle(tf_angle - travel_before)) >=
                          std::abs(st.payload.turn) - 2.0 * g_parameters.corner.turn_done_tolerance;
  const CornerVisionResult c = st.vision.step(ctx.image, in, fast, passed);
  if (c.event.kind == CornerEventKind::detected) ++st.payload.corner_id;
  if (c.event.kind == CornerEventKind::refined) ++st.payload.refine_id;
  if (c.event.kind != CornerEventKind::none) {
    st.payload.turn = c.event.turn;
    st.payload.theta_before = c.event.theta_before;
    st.payload.vertex_x = c.event.vertex.x();
    st.payload.vertex_y = c.event.vertex.y();
    st.payload.offset_x = c.event.offset_corner.x();
    st.payload.offset_y = c.event.offset_corner.y();
    st.payload.start_x = c.event.start.x();
    st.payload.start_y = c.event.start.y();
  }
  st.payload.look_ahead_edge = c.look_ahead_edge;
  st.payload.kappa_ahead = c.contour.kappa_ahead;
  st.payload.feedforward = c.contour.matched;
  fill_preview(st.vision, c, in, ctx, adaptive, st.ahead, st.payload);
  fill_contour(c.contour, st.vision.contour.depth_mm, r);
  fill_path(c.contour, st.vision.pipeline().log(), st.vision.pipeline().log().tangent_sign, st.path_index, r);
  r.corner_state = static_cast<std::uint8_t>(st.vision.corner_pending() ? 1 : 0);
  // Measured: the contour, or where it goes at a corner (until the camera finds the edge after
  // it). Neither: a failed scan, which the control partition's stale-vision policy ages.
  if (!c.contour.contour_valid && !st.vision.corner_known()) r.status = partitions::VisionStatus::scan_failed;
  r.corner = Vec2(st.payload.offset_x, st.payload.offset_y);
  put_payload(r, st.payload);
  r.scan_lines = static_cast<std::uint16_t>(st.vision.contour.scan.n_lines);
  r.pixels = static_cast<std::uint32_t>(ctx.image.width()) * r.scan_lines;
  return true;
}

void corner_control_enter(void* s, const ControlContext& ctx) {
  auto& st = *static_cast<CornerControlState*>(s);
  const bool continuing = g_relation.have && ctx.now_us - g_relation.last_now_us <= static_cast<TimeUs>(1.5e6 * ctx.dt_s);
  // A subtask of this skill that continues the previous one's motion (the lead-in into the main
  // subtask) keeps the planner's state: a corner the camera saw during the lead-in is still ahead
  // of the tool. After another skill (or another run) the planner starts afresh.
  const bool planner_continues = continuing && st.last_prepare_us >= 0 && ctx.now_us >= st.last_prepare_us &&
                                 ctx.now_us - st.last_prepare_us <= static_cast<TimeUs>(1.5e6 * ctx.dt_s);
  if (!planner_continues) st.planner.reset();
  st.planner.config = g_parameters.corner;
  st.v_spec = ctx.spec != nullptr ? ctx.spec->dir[0].velocity : 0.0;
  if (st.v_spec > 0.0) st.planner.config.v_normal = st.v_spec;
  st.planner.config.r_t = ctx.config->tool.radius_mm;
  st.planner.config.k_tool = ctx.config->tool.compliance_mm_n > 0.0 ? 1.0 / ctx.config->tool.compliance_mm_n : 0.0;
  st.planner.config.feedback_curve_coeff = 0.0;
  if (ctx.spec != nullptr && ctx.spec->dir[1].type == tff::ControlType::force &&
      ctx.spec->dir[5].type == tff::ControlType::tracking) {
    const tff::ForceTerm& f = ctx.spec->dir[1].force;
    st.planner.config.feedback_curve_coeff =
        0.5 * std::abs(f.setpoint) * ctx.spec->dir[5].tracking.gain * f.gain * f.compliance;
  }
  // `x: velocity V adaptive`: V is a cruise speed (skills/cruise_speed.hpp).
  st.planner.config.cruise = ctx.spec != nullptr && ctx.spec->dir[0].adaptive;
  if (st.planner.config.cruise) {
    const CruiseParameters& cp = g_parameters.cruise;
    st.cruise.qdot_max = ctx.config->robot.limits.qdot_max;
    st.cruise.qddot_max = ctx.config->robot.limits.qddot_max;
    st.cruise.speed_share = cp.speed_share;
    st.cruise.accel_share = cp.accel_share;
    st.cruise.max_accel = cp.max_accel;
    // c_f = ΔF_max·K^tr·K^f·k_inv/ρ with ΔF_max = force_share·|F^d| (cruise_speed.hpp).
    st.cruise.force_coeff = 0.0;
    if (ctx.spec->dir[1].type == tff::ControlType::force && ctx.spec->dir[5].type == tff::ControlType::tracking &&
        cp.feedforward_residual > 0.0) {
      const tff::ForceTerm& f = ctx.spec->dir[1].force;
      st.cruise.force_coeff = cp.force_share * std::abs(f.setpoint) * ctx.spec->dir[5].tracking.gain * f.gain *
                              f.compliance / cp.feedforward_residual;
    }
    if (!planner_continues) st.planner.set_speed(std::abs(ctx.V_tf_cmd_prev(0)));
    st.planner.config.cruise_force_bound = 0.0;
    if (ctx.spec->dir[1].type == tff::ControlType::force) {
      st.force_setpoint = ctx.spec->dir[1].force.setpoint;
      st.planner.config.cruise_force_bound = cp.force_bound_share * std::abs(st.force_setpoint);
    }
  }
  if (!continuing) {
    st.seen_corner = st.seen_refine = 0;
    st.last_state = CornerState::normal;
  }
}

/// The cruise plan from the latest preview (the subtask's speed is adaptive).
void plan_cruise_speed(const CornerControlState& st, const ControlContext& ctx, const CornerPayload& p,
                       CornerPlannerInput& in) {
  if (!st.planner.config.cruise || p.preview_kappa == 0 || ctx.J_ee == nullptr) return;
  path::SpeedPreview pv;
  pv.n_kappa = p.preview_kappa;
  pv.n_turn = p.preview_turn;
  pv.station_mm = static_cast<double>(p.preview_station_mm);
  for (int i = 0; i < path::kPreviewStations; ++i) {
    pv.kappa[i] = p.kappa[i];
    pv.ee_turn[i] = p.ee_turn[i];
  }
  const double travelled =
      std::hypot(in.tool.x - static_cast<double>(p.preview_x), in.tool.y - static_cast<double>(p.preview_y));
  CruiseConfig cfg = st.cruise;
  cfg.unseen_turn = p.preview_r_AB_mm > 0.0f ? 2.0 / static_cast<double>(p.preview_r_AB_mm) : 0.0;
  const CruisePlan plan = plan_cruise(pv, travelled, st.planner.config.v_normal, feed_joint_rates(*ctx.J_ee, ctx.T_ee_tf), cfg);
  in.cruise_valid = true;
  in.cruise_target = plan.target;
  in.cruise_accel = plan.accel;
}

void corner_control_prepare(void* s, const ControlContext& ctx, tff::TaskInputs& inputs, SkillControlOutput& out) {
  auto& st = *static_cast<CornerControlState*>(s);
  st.last_prepare_us = ctx.now_us;
  CornerPlannerInput in;
  in.dt_s = ctx.dt_s;
  const Vec3 F_abs = ctx.T_abs_tf.linear() * ctx.W_tf.head<3>();
  in.tool = path::actual_tool_position(path::planar_of(ctx.T_abs_tf), F_abs.x(), F_abs.y(),
                                       ctx.config->tool.compliance_mm_n);  // (6.16)
  in.task_z_up = task_z_up(ctx.T_abs_tf);
  in.F_y = ctx.W_tf(1);
  in.F_x = ctx.W_tf(0);
  in.force_error = in.F_y - st.force_setpoint;
  CornerPayload p;
  if (ctx.vision != nullptr && ctx.vision_info.usable() && get_payload(*ctx.vision, p)) {
    plan_cruise_speed(st, ctx, p, in);
    in.look_ahead_edge = p.look_ahead_edge;
    in.kappa_ahead = p.kappa_ahead;
    in.feedforward = p.feedforward;
    if (p.corner_id != st.seen_corner || p.refine_id != st.seen_refine) {
      in.event.kind = p.corner_id != st.seen_corner ? CornerEventKind::detected : CornerEventKind::refined;
      in.event.offset_corner = Vec2(p.offset_x, p.offset_y);
      in.event.start = Vec2(p.start_x, p.start_y);
      in.event.vertex = Vec2(p.vertex_x, p.vertex_y);
      in.event.turn = p.turn;
      in.event.theta_before = p.theta_before;
      if (p.corner_id != st.seen_corner) {
        out.add_event(kEventCornerDetected, p.turn);
      } else {
        out.add_event(kEventCornerRefined, (in.event.start - st.planner.corner().start).norm());
      }
      st.seen_corner = p.corner_id;
      st.seen_refine = p.refine_id;
    }
  }
  const CornerPlannerOutput o = st.planner.step(in);
  if (o.state != st.last_state) {
    out.add_event(kEventCornerState, static_cast<double>(o.state));
    st.last_state = o.state;
  }
  if (st.v_spec != 0.0) out.setpoint_scale(0) = o.v_x / st.v_spec;
  if (o.hold_normal && ctx.spec != nullptr && ctx.spec->dir[1].type == tff::ControlType::force &&
      ctx.spec->dir[1].force.setpoint != 0.0) {
    const double resultant = std::hypot(in.F_x, in.F_y);
    const double F_d = std::abs(ctx.spec->dir[1].force.setpoint);
    out.setpoint_scale(1) = resultant > F_d ? F_d / resultant : 1.0;
  }
  if (o.override_feedforward) {
    inputs.feedforward[kThz] = o.omega_ff;
    inputs.feedforward_valid[kThz] = true;
  }
}

void corner_control_finish(void* s, const ControlContext& ctx, const tff::ControllerOutput& controller,
                           SkillControlOutput& out) {
  auto& st = *static_cast<CornerControlState*>(s);
  end_effector_rotation(g_relation, ctx, controller, true, out);
  const bool seen = ctx.vision != nullptr && ctx.vision_info.usable() && ctx.vision->contour.valid;
  const CornerState cs = st.planner.state();
  if (seen || (cs != CornerState::slow_down && cs != CornerState::corner && cs != CornerState::speed_up &&
               cs != CornerState::inside_turn)) {
    return;
  }
  // §7.3: past the corner the camera has no contour under it; turn the end effector fast so
  // that the optical axis goes to the edge after the corner, known from the detection.
  const Pose T_abs_tf = out.set_relation ? ctx.T_abs_ee * out.T_ee_tf : ctx.T_abs_tf;
  const Pose T_abs_cam = ctx.T_abs_ee * ctx.config->camera.T_ee_cam;
  const DoubleContactGeometry g = geometry_at_depth(T_abs_tf, T_abs_cam, ctx.config->camera.contour_depth_mm);
  const CornerEvent& c = st.planner.corner();
  const double travel = c.theta_before + path::object_side(task_z_up(T_abs_tf)) * 1.5707963267948966;
  const Vec2 A(T_abs_tf.translation().x(), T_abs_tf.translation().y());
  const Vec2 target = corner_steering_target(A, g.r_AB.norm(), c.vertex, travel + c.turn);
  const double err = vision::wrap_angle(std::atan2(target.y() - A.y(), target.x() - A.x()) -
                                        std::atan2(g.r_AB.y(), g.r_AB.x()));
  double w = g_parameters.corner.K_steer * err;
  const double lim = g_parameters.contour_control.max_omega_vs;
  w = w > lim ? lim : (w < -lim ? -lim : w);
  out.ee_omega_z = task_z_up(T_abs_tf) * w;
  const double rate = controller.V_tf_cmd(5) + out.V_tf_add(5) - out.ee_omega_z;
  g_relation.next_T_ee_tf = turned_about_z(ctx.T_abs_ee.inverse() * T_abs_tf, rate * ctx.dt_s);
}

const SkillHooks kCornerFollowing{
    "corner_following", &g_corner_control, &g_corner_vision, corner_control_enter, corner_control_prepare,
    corner_control_finish, corner_vision_enter, corner_vision_process, skill_event_name, contour_following_limits};

const SkillHooks kContourFollowing{
    "contour_following", &g_corner_control, &g_corner_vision, corner_control_enter, corner_control_prepare,
    corner_control_finish, corner_vision_enter, corner_vision_process, skill_event_name, contour_following_limits};

// ---------------- camera positioning (§8.2, SUBTASK 1.8) ----------------

struct PositioningPayload {
  double search_x_mm = 0.0;  ///< where to move the optical axis along the camera x axis (search)
};

struct PositioningVisionState {
  ContourVision vision;
};
PositioningVisionState g_positioning_vision;

bool positioning_vision_process(void* s, const VisionContext& ctx, VisionResult& r) {
  auto& st = *static_cast<PositioningVisionState*>(s);
  if (!ctx.pose_valid) {
    r.status = partitions::VisionStatus::no_pose;
    return true;
  }
  st.vision.config = contour_vision_config(ctx);
  path::PlanarPose coc{};
  const ContourVisionResult c = st.vision.measure(ctx.image, image_input(ctx), coc);
  fill_contour(c, st.vision.config.depth_mm, r);
  if (!c.contour_valid) {
    // No contour under the camera (§4.5.1, 1.2: search the edge): is the optical axis over
    // the dark object or over the background? The search moves it across the edge.
    const vision::ImageView& im = ctx.image;
    long sum = 0;
    int n = 0;
    for (int v = im.height() / 2 - 2; v <= im.height() / 2 + 2; ++v)
      for (int u = 0; u < im.width(); ++u, ++n) sum += im.at(u, v);
    const double mean = n > 0 ? static_cast<double>(sum) / n : 255.0;
    const bool over_object = mean < vision::kDefaultThreshold;
    const bool object_left = ctx.config->vision.object_side == partitions::ObjectSide::left;
    PositioningPayload p;
    p.search_x_mm = (over_object == object_left ? 1.0 : -1.0) * g_parameters.search_step_mm;
    put_payload(r, p);
    r.status = partitions::VisionStatus::scan_failed;
    return true;
  }
  // "y feature distance in camera frame": the camera relative to the contour along the task
  // y axis, from the contour's offset along the camera x axis.
  const Pose T_abs_tf = ctx.pose.T_abs_ee * ctx.pose.T_ee_tf;
  const Mat3 R_tf_cam = T_abs_tf.linear().transpose() * ctx.T_abs_cam.linear();
  const double ct = std::cos(c.theta_cam), sn = std::sin(c.theta_cam);
  const Vec3 d_cam = c.x_cam_mm * ct * Vec3(ct, sn, 0.0);  // optical axis → contour line
  const Vec3 d_tf = R_tf_cam * d_cam;
  for (int i = 0; i < 3; ++i) {
    r.feature[i] = -d_tf(i);
    r.feature_valid[i] = true;
  }
  r.feature[kThz] = -(R_tf_cam(2, 2) >= 0.0 ? 1.0 : -1.0) * c.theta_cam;
  r.feature_valid[kThz] = true;
  return true;
}

void positioning_control_finish(void* s, const ControlContext& ctx, const tff::ControllerOutput& controller,
                                SkillControlOutput& out) {
  end_effector_rotation(*static_cast<RelationCarry*>(s), ctx, controller, false, out);
  PositioningPayload p;
  if (ctx.vision != nullptr && ctx.vision_info.usable() && !ctx.vision->contour.valid && get_payload(*ctx.vision, p)) {
    // Search: turn the end effector as if the contour were seen at search_x_mm (6.4).
    ContourControlConfig cfg = g_parameters.contour_control;
    cfg.depth_mm = ctx.config->camera.contour_depth_mm;
    cfg.use_omega2 = false;
    ContourSighting seen;
    seen.valid = true;
    seen.x_cam_mm = p.search_x_mm;
    const Pose T_abs_tf = out.set_relation ? ctx.T_abs_ee * out.T_ee_tf : ctx.T_abs_tf;
    const ContourControlOutput w =
        contour_rotation(cfg, controller.V_tf_cmd, seen, T_abs_tf, ctx.T_abs_ee * ctx.config->camera.T_ee_cam);
    out.ee_omega_z = task_z_up(T_abs_tf) * w.omega_vs;
  }
}

const SkillHooks kCameraPositioning{
    "camera_positioning", &g_relation, &g_positioning_vision, nullptr, nullptr, positioning_control_finish,
    nullptr, positioning_vision_process, skill_event_name, nullptr, /*needs_exposed_image=*/true};

// ---------------- 3D alignment (chapter 5) ----------------

struct AlignmentPayload {
  double V_cam[6] = {};
  std::uint8_t step = 1;
  bool done = false;
  bool valid = false;
};

struct AlignmentVisionState {
  Alignment alignment;
};
AlignmentVisionState g_alignment_vision;

struct AlignmentControlState {
  std::uint8_t last_step = 0;
};
AlignmentControlState g_alignment_control;

void alignment_vision_enter(void* s, const VisionContext& ctx) {
  auto& st = *static_cast<AlignmentVisionState*>(s);
  st.alignment.config = g_parameters.alignment;
  st.alignment.config.camera = sub_image_camera(*ctx.config, ctx.window_u0, ctx.window_v0);
  st.alignment.reset();
}

bool alignment_vision_process(void* s, const VisionContext& ctx, VisionResult& r) {
  auto& st = *static_cast<AlignmentVisionState*>(s);
  const AlignmentOutput o = st.alignment.step(ctx.image);  // (5.1)-(5.4)
  AlignmentPayload p;
  for (int i = 0; i < 6; ++i) p.V_cam[i] = o.V_cam(i);
  p.step = static_cast<std::uint8_t>(o.step);
  p.done = o.done;
  p.valid = o.m.valid;
  put_payload(r, p);
  // Features for until-conditions (camera frame = task frame), published once the four steps
  // have ended (every end condition held for hold_samples images): a program's until-clause
  // on them then fires on the skill's own global end condition, not on a lucky noisy image.
  if (o.m.valid && (o.done || kDebugAlways)) {
    const double mm_per_px = st.alignment.config.camera.mu_p * -o.m.z_m / st.alignment.config.camera.f;
    r.feature[0] = -o.m.e_x_px * mm_per_px;
    r.feature[1] = -o.m.e_y_px * mm_per_px;
    r.feature[2] = o.m.z_m;  // the object plane's depth (5.4)
    r.feature[3] = o.m.tilt_x;
    r.feature[4] = o.m.tilt_y;
    r.feature[5] = o.m.phi;
    for (bool& v : r.feature_valid) v = true;
  }
  r.corner_state = p.step;
  r.pixels = static_cast<std::uint32_t>(ctx.image.width()) * static_cast<std::uint32_t>(ctx.image.height());
  return true;
}

void alignment_control_enter(void* s, const ControlContext&) { static_cast<AlignmentControlState*>(s)->last_step = 0; }

void alignment_control_finish(void* s, const ControlContext& ctx, const tff::ControllerOutput&, SkillControlOutput& out) {
  auto& st = *static_cast<AlignmentControlState*>(s);
  AlignmentPayload p;
  if (ctx.vision == nullptr || !ctx.vision_info.usable() || !get_payload(*ctx.vision, p) || !p.valid) return;
  // The task frame is the camera frame (§5.1): the alignment twist adds to the program's.
  const Pose T_tf_cam = ctx.T_abs_tf.inverse() * ctx.T_abs_ee * ctx.config->camera.T_ee_cam;
  Twist V_cam;
  for (int i = 0; i < 6; ++i) V_cam(i) = p.V_cam[i];
  out.V_tf_add = transform_twist(T_tf_cam, V_cam);
  if (p.step != st.last_step) {
    out.add_event(kEventAlignmentStep, p.step);
    st.last_step = p.step;
  }
  if (p.done) out.add_event(kEventAlignmentDone, 1.0);
}

const SkillHooks kAlignment{
    "alignment", &g_alignment_control, &g_alignment_vision, alignment_control_enter, nullptr, alignment_control_finish,
    alignment_vision_enter, alignment_vision_process, skill_event_name, nullptr, /*needs_exposed_image=*/true};

// ---------------- guarded approach (§8.3) ----------------

struct GuardedPayload {
  bool visible = false;
  double distance_mm = 0.0;
};

/// The shared force + vision axis of a guarded approach (a1): the first axial force direction
/// with a vision term, or -1.
int shared_axis(const tff::SubtaskSpec* spec) {
  if (spec == nullptr) return -1;
  for (int i = 0; i < 3; ++i) {
    if (spec->dir[i].type == tff::ControlType::force && spec->dir[i].shared_vision) return i;
  }
  return -1;
}

bool guarded_vision_process(void*, const VisionContext& ctx, VisionResult& r) {
  GuardedPayload g;
  const int axis = shared_axis(ctx.spec);
  if (!ctx.pose_valid || axis < 0) {
    put_payload(r, g);
    if (!ctx.pose_valid) r.status = partitions::VisionStatus::no_pose;
    return true;
  }
  // Where the probe and the approach direction appear: the tool centre and the task axis
  // through the hand-eye calibration. (3.22)
  const FirmwareConfig& cfg = *ctx.config;
  const vision::CameraIntrinsics cam = sub_image_camera(cfg, ctx.window_u0, ctx.window_v0);
  const Pose T_cam_tcp = cfg.camera.T_ee_cam.inverse() * cfg.tool.T_ee_tcp;
  const Pose T_cam_tf = ctx.T_abs_cam.inverse() * ctx.pose.T_abs_ee * ctx.pose.T_ee_tf;
  const auto tip = vision::project(cam, T_cam_tcp.translation());
  if (!tip.ok()) {
    put_payload(r, g);
    return true;
  }
  const Vec3 d = T_cam_tf.linear().col(axis);
  const ProbeGap gap = probe_gap(ctx.image, vision::to_u(cam, tip->x_p), vision::to_v(cam, tip->y_p), d.x(), -d.y());
  const double mm_per_px = cam.mu_p * -T_cam_tcp.translation().z() / cam.f;
  g.visible = gap.visible;
  g.distance_mm = gap.gap_px * mm_per_px;
  put_payload(r, g);
  r.feature[axis] = -g.distance_mm;  // the frame relative to the object (Table 3.1 sense)
  r.feature_valid[axis] = g.visible;
  r.scan_lines = static_cast<std::uint16_t>(ProbeGapConfig{}.rays);
  return true;
}

void guarded_control_finish(void*, const ControlContext& ctx, const tff::ControllerOutput& controller,
                            SkillControlOutput& out) {
  if (ctx.spec == nullptr) return;
  // The shared force + vision direction (a1): replace its vision term by the capped one.
  for (int i = 0; i < 3; ++i) {
    const tff::DirectionSpec& d = ctx.spec->dir[i];
    if (d.type != tff::ControlType::force || !d.shared_vision) continue;
    GuardedPayload g;
    const bool have = ctx.vision != nullptr && ctx.vision_info.usable() && get_payload(*ctx.vision, g);
    GuardedApproachConfig cfg = g_parameters.guarded;
    cfg.K_f = d.force.gain;
    cfg.k_inv = d.force.compliance;
    cfg.F_d = d.force.setpoint;
    cfg.K_vs = d.vision.gain;
    // The distance still to go: the programmed feature set-point is the frame relative to the
    // object where the vision part stops (f^d − f^m with f^m = −distance).
    const double to_go = g.distance_mm + d.vision.setpoint;
    // No usable result (stale, or an unexposed image, which carries no payload): no
    // measurement, not free space.
    const ApproachView view = !have ? ApproachView::no_measurement : g.visible ? ApproachView::object : ApproachView::clear;
    const GuardedApproachOutput o = guarded_approach(cfg, ctx.W_tf(i), view, to_go);  // (4.1)
    out.V_tf_add(i) = o.v_vision - controller.dir[i].vision_term;
    if (o.capped) out.add_event(kEventVisionCapped, 1.0);
  }
}

const SkillHooks kGuardedApproach{
    "guarded_approach", nullptr, nullptr, nullptr, nullptr, guarded_control_finish,
    nullptr, guarded_vision_process, skill_event_name, nullptr, /*needs_exposed_image=*/true};

// ---------------- edge following (§8.4, TASK 5b) ----------------

bool edge_vision_process(void*, const VisionContext& ctx, VisionResult& r) {
  if (!ctx.pose_valid) {
    r.status = partitions::VisionStatus::no_pose;
    return true;
  }
  vision::ScanConfig sc = ctx.config->vision.scan;
  const vision::CameraIntrinsics cam = sub_image_camera(*ctx.config, ctx.window_u0, ctx.window_v0);
  sc.principal = {cam.c_x, cam.c_y};
  const vision::ContourScan scan = vision::scan_contour(ctx.image, sc);
  const double z = ctx.config->camera.contour_depth_mm;
  const EdgeFeatures f = edge_features(scan, cam, z, g_parameters.edge);  // (6.10)
  r.contour.valid = f.valid;
  r.contour.scan = static_cast<std::uint8_t>(scan.status);
  r.contour.x_p = scan.tangent.x_p;
  r.contour.theta = scan.tangent.theta;
  r.contour.z_cam = z;
  if (!f.valid) {
    r.status = partitions::VisionStatus::scan_failed;
    return true;
  }
  r.contour.x_cam = vision::contour_offset_mm(cam, scan.tangent.x_p, z);
  // The lateral camera's x axis and the task frame's y axis: map through the mounting.
  const Pose T_abs_tf = ctx.pose.T_abs_ee * ctx.pose.T_ee_tf;
  const Mat3 R_tf_cam = T_abs_tf.linear().transpose() * ctx.T_abs_cam.linear();
  const double sy = R_tf_cam(1, 0) >= 0.0 ? 1.0 : -1.0;  // task y along ± camera x
  const double sz = R_tf_cam(2, 2) >= 0.0 ? 1.0 : -1.0;  // task z along ± camera z
  r.feature[1] = sy * f.distance_mm;
  r.feature_valid[1] = true;
  r.feature[kThz] = sz * f.angle;
  r.feature_valid[kThz] = true;
  return true;
}

const SkillHooks kEdgeFollowing{
    "edge_following", nullptr, nullptr, nullptr, nullptr, nullptr, nullptr, edge_vision_process, skill_event_name};

}  // namespace

SkillParameters& skill_parameters() { return g_parameters; }

const char* skill_event_name(std::uint16_t code) {
  switch (code) {
    case kEventCornerDetected: return "corner_detected";
    case kEventCornerRefined: return "corner_refined";
    case kEventCornerState: return "corner_state";
    case kEventAlignmentStep: return "alignment_step";
    case kEventAlignmentDone: return "alignment_done";
    case kEventVisionCapped: return "vision_capped";
    default: return "unknown";
  }
}

const partitions::SkillHooks* find_skill(partitions::SkillId id) {
  switch (id) {
    case SkillId::contour_following: return &kContourFollowing;
    case SkillId::corner_following: return &kCornerFollowing;
    case SkillId::alignment: return &kAlignment;
    case SkillId::guarded_approach: return &kGuardedApproach;
    case SkillId::edge_following: return &kEdgeFollowing;
    case SkillId::camera_positioning: return &kCameraPositioning;
    default: return nullptr;
  }
}

}  // namespace visforce::skills
