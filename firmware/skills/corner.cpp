#include "skills/corner.hpp"

#include <cmath>

#include "path/feedforward.hpp"
#include "vision/curvature.hpp"

namespace visforce::skills {

// (6.10)-(6.14) for a line given by a point and its angle.
Result<vision::PlanarLine> image_line_to_plane(const vision::PlanarLine& image_line, const ContourImageInput& in,
                                               const ContourVisionConfig& cfg) {
  const Pose T_abs_cam = in.T_abs_ee * in.T_ee_cam;
  const auto depth = contour_depth(cfg.depth_mm, cfg.plane_z_abs, T_abs_cam);
  if (!depth.ok()) return depth.error();
  const Vec3 P_cam = vision::back_project(cfg.camera, {image_line.x, image_line.y}, depth.value());
  const Vec3 P = T_abs_cam * P_cam;
  const Vec3 n = T_abs_cam.linear() * Vec3(std::cos(image_line.theta), std::sin(image_line.theta), 0.0);
  const double inv_k = cfg.k_cam > 0.0 ? 1.0 / cfg.k_cam : 0.0;
  return vision::PlanarLine{P.x() + in.F_abs.x() * inv_k, P.y() + in.F_abs.y() * inv_k, std::atan2(n.y(), n.x())};
}

Result<vision::PlanarLine> plane_line_to_image(const vision::PlanarLine& plane_line, const ContourImageInput& in,
                                               const ContourVisionConfig& cfg) {
  const Pose T_abs_cam = in.T_abs_ee * in.T_ee_cam;
  const double inv_k = cfg.k_cam > 0.0 ? 1.0 / cfg.k_cam : 0.0;
  // The contour's plane at the depth image_line_to_plane measures at (the fixed calibration
  // depth, or the plane's), so that the two are inverses.
  const auto depth = contour_depth(cfg.depth_mm, cfg.plane_z_abs, T_abs_cam);
  if (!depth.ok()) return depth.error();
  const double plane_z = (T_abs_cam * Vec3(0.0, 0.0, depth.value())).z();
  const Vec3 P(plane_line.x - in.F_abs.x() * inv_k, plane_line.y - in.F_abs.y() * inv_k, plane_z);
  const Vec3 P_cam = T_abs_cam.inverse() * P;
  const auto p = vision::project(cfg.camera, P_cam);
  if (!p.ok()) return p.error();
  const Vec3 n = T_abs_cam.linear().transpose() * Vec3(std::cos(plane_line.theta), std::sin(plane_line.theta), 0.0);
  return vision::PlanarLine{p->x_p, p->y_p, std::atan2(n.y(), n.x())};
}

void CornerVision::reset() {
  vision_.reset();
  kappa_recent_ = 0.0;
  pending_ = false;
  awaiting_ = false;
  refined_ = false;
  restart_log_ = false;
  have_line_ = false;
  queued_ = false;
  event_ = {};
}

namespace {

// The tool's path at a corner of the contour, from the corrected offset contour before it (the
// tool line, normal towards the free side) and the corrected contour after it (normal towards
// the free side), in the plane: the contour's vertex V, and where the tool's corner manoeuvre
// starts: convex, the arc of radius r_t about V begins abeam V, so V itself is the reference;
// concave, the tool path has a vertex Q where the two lines offset by r_t meet (the tool then
// touches both walls).
struct CornerGeometry {
  bool ok = false;
  Vec2 vertex = Vec2::Zero();
  Vec2 offset_corner = Vec2::Zero();  ///< (7.4)
  Vec2 start = Vec2::Zero();          ///< V (convex) or Q (concave)
  double turn = 0.0;
};

CornerGeometry corner_geometry(const vision::PlanarLine& tool_line, const vision::PlanarLine& after, double r_t,
                               double object_side) {
  CornerGeometry g;
  g.turn = vision::wrap_angle(after.theta - tool_line.theta);
  const vision::PlanarLine before{tool_line.x - r_t * std::cos(tool_line.theta), tool_line.y - r_t * std::sin(tool_line.theta),
                                  tool_line.theta};
  const auto v = vision::line_intersection(before, after);
  const auto oc = vision::offset_corner(tool_line, after);  // (7.1)-(7.4)
  if (!v.ok() || !oc.ok()) return g;
  g.vertex = v.value();
  g.offset_corner = oc.value();
  if (object_side * g.turn > 0.0) {
    g.start = g.vertex;
  } else {
    const vision::PlanarLine after_offset{after.x + r_t * std::cos(after.theta), after.y + r_t * std::sin(after.theta),
                                          after.theta};
    const auto q = vision::line_intersection(tool_line, after_offset);
    if (!q.ok()) return g;
    g.start = q.value();
  }
  g.ok = true;
  return g;
}

CornerEvent corner_event(CornerEventKind kind, const CornerGeometry& g, double theta_before) {
  CornerEvent e;
  e.kind = kind;
  e.offset_corner = g.offset_corner;
  e.start = g.start;
  e.vertex = g.vertex;
  e.turn = g.turn;
  e.theta_before = theta_before;
  return e;
}

}  // namespace

void CornerVision::queue_second_corner(const vision::PlanarLine& seen, double side, double threshold) {
  if (queued_) return;
  // The tool line along the pending corner's edge after, and the edge the camera sees now.
  const vision::PlanarLine along{after_line_.x + contour.r_t * std::cos(after_line_.theta),
                                 after_line_.y + contour.r_t * std::sin(after_line_.theta), after_line_.theta};
  const CornerGeometry g = corner_geometry(along, seen, contour.r_t, side);  // (7.1)-(7.4)
  if (!g.ok || !(std::abs(g.turn) > threshold)) return;
  queued_event_ = corner_event(CornerEventKind::detected, g, along.theta);
  queued_tool_line_ = along;
  queued_after_line_ = seen;
  queued_ = true;
}

CornerVisionResult CornerVision::step(const vision::ImageView& image, const ContourImageInput& in, bool ee_turning_fast,
                                      bool corner_passed) {
  vision_.config = contour;
  CornerVisionResult out;
  if (corner_passed) pending_ = false;
  // A second corner found while the first was pending becomes the pending one once the tool
  // has passed the first: its edge after is already measured (it is what revealed it).
  if (queued_ && !pending_) {
    queued_ = false;
    event_ = queued_event_;
    out.event = event_;
    tool_line_ = queued_tool_line_;
    after_line_ = queued_after_line_;
    pending_ = true;
    awaiting_ = false;
    refined_ = true;
    restart_log_ = false;
  }
  // Past the corner, a camera that never found the edge after it gives up two camera leads on.
  if (awaiting_ && !pending_) {
    const Vec3 A = (in.T_abs_ee * in.T_ee_tf).translation();
    const Vec3 B = (in.T_abs_ee * in.T_ee_cam).translation();
    const double lead = std::hypot(B.x() - A.x(), B.y() - A.y());
    if (std::hypot(A.x() - event_.start.x(), A.y() - event_.start.y()) > 2.0 * lead) awaiting_ = false;
  }
  path::PlanarPose coc{};
  out.contour = vision_.measure(image, in, coc);
  const double threshold = corner.detector.min_angle_change;
  const Pose T_abs_tf = in.T_abs_ee * in.T_ee_tf;
  const double side = path::object_side(T_abs_tf.linear()(2, 2) >= 0.0 ? 1.0 : -1.0);  // +1: object on the left
  // Lines here have their normal towards the free side (the tool's side, the bright one): the
  // logged frame's normal points there when the tool is on its +x side (offset_sign > 0).
  const double flip = contour.offset_sign >= 0.0 ? 0.0 : 3.14159265358979323846;
  const vision::PlanarLine coc_line{coc.x, coc.y, vision::wrap_angle(coc.theta + flip)};
  // The contour line measured now (not offset), oriented like coc_line.
  auto seen_line = [&](vision::PlanarLine& l) {
    const auto cc = image_line_to_plane({out.contour.x_p, 0.0, out.contour.theta_cam}, in, contour);
    if (!cc.ok()) return false;
    l = cc.value();
    if (std::abs(vision::wrap_angle(l.theta - coc_line.theta)) > 0.5 * 3.14159265358979323846) {
      l.theta = vision::wrap_angle(l.theta + 3.14159265358979323846);
    }
    return true;
  };
  // What a smooth contour would turn by from the last measured line to a point p: a corner is a
  // turn well beyond that. (On a tight arc a scan window's chord, or a line found a few mm
  // further on, differs from the last tangent by κ times the distance.)
  auto beyond_smooth = [&](double turn, double px, double py) {
    const double d = std::hypot(px - last_contour_.x, py - last_contour_.y);
    return std::abs(turn - kappa_recent_ * d) > threshold;
  };
  // A tangent that turned by more than a corner since the last image is not the contour ahead:
  // near the vertex the tracking window can lock onto the edge after the corner. It is a corner
  // cue, handled as a failed scan (below), and never published as the contour.
  vision::PlanarLine cc;
  const bool have_seen = out.contour.contour_valid && seen_line(cc);
  if (have_seen && !corner_known() && have_line_ && !ee_turning_fast &&
      beyond_smooth(vision::wrap_angle(cc.theta - last_contour_.theta), cc.x, cc.y)) {
    out.contour.contour_valid = false;
    out.contour_jumped = true;
  }
  if (out.contour.contour_valid) {
    const bool after_corner =
        corner_known() && std::abs(vision::wrap_angle(coc_line.theta - tool_line_.theta)) > 0.5 * threshold;
    if (have_seen) {
      last_contour_ = cc;
      have_line_ = true;
      // §7.2: refine the corner once the camera is back over the contour after it.
      if (after_corner && !refined_ && !ee_turning_fast &&
          std::abs(out.contour.x_cam_mm) <= corner.refine_max_x_cam_mm) {
        const CornerGeometry g = corner_geometry(tool_line_, cc, contour.r_t, side);  // (7.1)-(7.4)
        // The refinement sharpens the detection; a line that turns or moves the corner by more
        // than a corner's worth is another edge (past a second corner close after this one).
        const bool same_edge = g.ok && std::abs(vision::wrap_angle(g.turn - event_.turn)) < 0.5 * threshold &&
                               (g.vertex - event_.vertex).norm() < contour.r_t;
        if (!same_edge) queue_second_corner(cc, side, threshold);
        if (same_edge) {
          event_ = corner_event(CornerEventKind::refined, g, event_.theta_before);
          out.event = event_;
          refined_ = true;
          after_line_ = cc;
        }
      } else if (after_corner && refined_ && !ee_turning_fast &&
                 std::abs(out.contour.x_cam_mm) <= corner.refine_max_x_cam_mm &&
                 std::abs(vision::wrap_angle(cc.theta - after_line_.theta)) > threshold) {
        queue_second_corner(cc, side, threshold);  // the camera has turned a second corner
      }
    }
    // Logged only with the optical axis close to the contour (§6.4.3, footnote 5).
    if (!ee_turning_fast && in.log_contour && std::abs(out.contour.x_cam_mm) <= contour.max_log_x_cam_mm) {
      if (after_corner && !restart_log_) {
        vision_.log().clear();  // the log restarts with the edge after the corner
        restart_log_ = true;
      }
      if (after_corner && refined_) awaiting_ = false;  // the edge after the corner is measured
      out.contour.append = vision_.log().append(coc.x, coc.y, coc.theta, in.t_us);
      out.contour.logged = out.contour.append == path::AppendResult::appended ||
                           out.contour.append == path::AppendResult::dropped_oldest;
      if (out.contour.logged) out.contour.entry = vision_.log().newest();
      if (out.contour.logged && !pending_) {
        tool_line_ = coc_line;
        // The curvature of the newest stretch of the log (3.21): what "smooth" means above.
        const path::PathLog& log = vision_.log();
        const auto k = path::curvature_at(log, log.size() - 1, contour.m, contour.curvature);
        kappa_recent_ = k.ok() ? k->fit.kappa : 0.0;
      }
    }
    // Beyond the book (§7.4): the top lines must see the edge too (only where it matters: above
    // the speed the centre lines alone see corners at).
    if (!pending_ && corner.look_ahead_rows > 0.0 &&
        (corner.look_ahead_always || std::abs(in.v_x) > corner.look_ahead_above_mm_s)) {
      vision::ScanConfig ahead = contour.scan;
      ahead.frame.u_c = 0.5 * (image.width() - 1);
      ahead.frame.v_c = 0.5 * (image.height() - 1) - corner.look_ahead_rows;
      const vision::ContourScan scan = vision::scan_contour(image, ahead);
      out.look_ahead_edge = scan.ok();
      if (scan.ok()) {
        // Where the contour runs beyond the optical axis (the cruise-speed preview's far end).
        const auto p = image_line_to_plane({scan.tangent.point_x, scan.tangent.point_y, scan.tangent.theta}, in, contour);
        if (p.ok()) {
          out.ahead_valid = true;
          out.ahead_contour = Vec2(p->x, p->y);
        }
      }
    }
  } else if (!corner_known() && have_line_ && !ee_turning_fast) {
    const auto prev = plane_line_to_image(last_contour_, in, contour);
    if (prev.ok()) {
      // Which side of the direction of travel the object lies on in this image: the task x axis
      // seen in the camera against the previous line's tangent.
      const Pose T_abs_cam = in.T_abs_ee * in.T_ee_cam;
      const Vec3 x_cam = T_abs_cam.linear().transpose() * T_abs_tf.linear().col(0);
      const double along = -std::sin(prev->theta) * x_cam.x() + std::cos(prev->theta) * x_cam.y();
      vision::CornerConfig dc = corner.detector;
      dc.object_side = along >= 0.0 ? 1.0 : -1.0;
      const vision::CornerDetection det = vision::detect_corner(image, prev.value(), dc);
      out.corner_status = det.status;
      if (det.status == vision::CornerStatus::corner) {
        const auto after = image_line_to_plane(det.after, in, contour);
        if (after.ok()) {
          const CornerGeometry g = corner_geometry(tool_line_, after.value(), contour.r_t, side);  // (7.1)-(7.4)
          if (g.ok && beyond_smooth(g.turn, after->x, after->y)) {
            event_ = corner_event(CornerEventKind::detected, g, tool_line_.theta);
            out.event = event_;
            after_line_ = after.value();
            queued_ = false;
            pending_ = true;
            awaiting_ = true;
            refined_ = false;
            restart_log_ = false;
          }
        }
      }
    }
  }
  if (!pending_) vision_.match_and_feedforward(in, out.contour);
  return out;
}

Vec2 corner_steering_target(const Vec2& A, double r_AB, const Vec2& vertex, double after_angle) {
  const Vec2 d(std::cos(after_angle), std::sin(after_angle));
  const Vec2 w = vertex - A;
  // |w + λ d| = r_AB, λ >= 0: λ² + 2λ(w·d) + |w|² − r² = 0.
  const double b = w.dot(d);
  const double disc = b * b - (w.squaredNorm() - r_AB * r_AB);
  if (disc < 0.0) return vertex;
  const double lambda = -b + std::sqrt(disc);
  return lambda > 0.0 ? Vec2(vertex + lambda * d) : vertex;
}

const char* to_string(CornerState s) {
  switch (s) {
    case CornerState::normal: return "normal";
    case CornerState::look_ahead: return "look_ahead";
    case CornerState::slow_down: return "slow_down";
    case CornerState::corner: return "corner";
    case CornerState::speed_up: return "speed_up";
    case CornerState::inside_turn: return "inside_turn";
  }
  return "unknown";
}

void CornerPlanner::reset() {
  state_ = CornerState::normal;
  v_ = -1.0;
  corner_ = {};
  has_next_ = false;
  turned_ = 0.0;
  blind_hold_ = 0.0;
}

void CornerPlanner::corner_arc(const CornerPlannerInput& in, CornerPlannerOutput& out) {
  const CornerPlannerConfig& c = config;
  turned_ += vision::wrap_angle(in.tool.theta - theta_prev_);
  theta_prev_ = in.tool.theta;
  v_ = c.v_corner;
  const double sign = corner_.turn >= 0.0 ? 1.0 : -1.0;
  out.override_feedforward = true;
  out.omega_ff = path::corner_arc_feedforward(v_, c.r_t, in.F_y, c.k_tool, sign, in.task_z_up);  // (7.5)
  if (sign * turned_ >= sign * corner_.turn - c.turn_done_tolerance) {
    state_ = CornerState::speed_up;
    out.corner_passed = true;
    out.omega_ff = 0.0;
  }
}

void CornerPlanner::inside_turn(const CornerPlannerInput& in, CornerPlannerOutput& out) {
  // Beyond the book: at an inside corner the tool path has a vertex. The tool stands in the
  // corner against both walls while the task frame turns (no mass moves) until x runs along the
  // second wall; then the tool goes on.
  const CornerPlannerConfig& c = config;
  turned_ += vision::wrap_angle(in.tool.theta - theta_prev_);
  theta_prev_ = in.tool.theta;
  v_ = 0.0;
  out.hold_normal = true;  // against both walls: the push eased as the wedge adds their reactions
  const double sign = corner_.turn >= 0.0 ? 1.0 : -1.0;
  out.override_feedforward = true;
  out.omega_ff = (in.task_z_up < 0.0 ? -1.0 : 1.0) * sign * c.inside_turn_rate;
  if (sign * turned_ >= sign * corner_.turn - c.turn_done_tolerance) {
    state_ = CornerState::speed_up;
    out.corner_passed = true;
    out.omega_ff = 0.0;
    v_ = c.v_inside;
  }
}

double CornerPlanner::curve_limited(double v, double kappa_ahead, bool feedforward) const {
  if (!config.adaptive_speed || !(kappa_ahead > 0.0)) return v;
  double cap = config.curve_turn_rate > 0.0 ? config.curve_turn_rate / kappa_ahead : v;
  if (!feedforward && config.feedback_curve_coeff > 0.0) {
    const double fb = std::sqrt(config.feedback_curve_coeff / kappa_ahead);
    cap = fb < cap ? fb : cap;
  }
  if (cap < config.v_corner) cap = config.v_corner;
  return v < cap ? v : cap;
}

double CornerPlanner::cruise_limited(double v, const CornerPlannerInput& in) const {
  if (!config.cruise) return curve_limited(v, in.kappa_ahead, in.feedforward);
  // No preview (the tool not matched in the log, e.g. after a corner restarted it): chapter 7's
  // caps, at no more than the speed the centre lines alone see corners at.
  double cap = in.cruise_valid ? in.cruise_target
                               : curve_limited(v < config.v_centre_limit ? v : config.v_centre_limit, in.kappa_ahead,
                                               in.feedforward);
  const double bound = config.cruise_force_bound;
  const double e = std::abs(in.force_error);
  if (bound > 0.0 && e > 0.5 * bound) {
    // Past three quarters the speed falls, at up to the planner's deceleration at the bound.
    const double a = in.cruise_valid && in.cruise_accel > 0.0 ? in.cruise_accel : config.a_slow_down;
    const double over = e > 0.75 * bound ? (e - 0.75 * bound) / (0.25 * bound) : 0.0;
    const double governed = v_ - a * in.dt_s * (over < 1.0 ? over : 1.0);
    const double floor = governed < config.v_corner ? config.v_corner : governed;
    cap = floor < cap ? floor : cap;
  }
  return v < cap ? v : cap;
}

CornerPlannerOutput CornerPlanner::step(const CornerPlannerInput& in) {
  const CornerPlannerConfig& c = config;
  if (v_ < 0.0) v_ = c.v_normal;
  CornerPlannerOutput out;
  if (in.event.kind == CornerEventKind::detected && (state_ == CornerState::normal || state_ == CornerState::look_ahead ||
                                                     state_ == CornerState::speed_up)) {
    corner_ = in.event;
    state_ = CornerState::slow_down;
    blind_hold_ = 0.0;
  } else if (in.event.kind == CornerEventKind::detected) {
    next_ = in.event;  // the next corner, seen while this one is being taken
    has_next_ = true;
  } else if (in.event.kind == CornerEventKind::refined && state_ == CornerState::slow_down) {
    corner_.offset_corner = in.event.offset_corner;
    corner_.start = in.event.start;
    corner_.vertex = in.event.vertex;
    corner_.turn = in.event.turn;
  }
  if (has_next_ && (state_ == CornerState::normal || state_ == CornerState::look_ahead || state_ == CornerState::speed_up)) {
    corner_ = next_;
    state_ = CornerState::slow_down;
    blind_hold_ = 0.0;
    has_next_ = false;
  }
  const Vec2 dir(std::cos(in.tool.theta), std::sin(in.tool.theta));
  // Where the corner manoeuvre starts (corner_geometry): convex, abeam the vertex V, where the
  // tool path's arc of radius r_t about V begins ((7.1)'s offset corner, the tool line meeting
  // the contour after the corner, lies r_t·cot(turn) before it: the same only at 90°); concave,
  // at the tool path's own vertex Q, where the tool touches both walls.
  const bool convex = path::object_side(in.task_z_up) * corner_.turn > 0.0;
  const Vec2 to_corner = corner_.start - Vec2(in.tool.x, in.tool.y);
  const double v_arrive = convex ? c.v_corner : c.v_inside;
  switch (state_) {
    case CornerState::normal:
    case CornerState::look_ahead: {
      if (!in.look_ahead_edge) {
        blind_hold_ = c.look_ahead_hold_mm;
      } else if (blind_hold_ > 0.0) {
        blind_hold_ -= v_ * in.dt_s;
      }
      const bool blind = blind_hold_ > 0.0 && c.v_normal > c.v_centre_limit;
      state_ = blind ? CornerState::look_ahead : CornerState::normal;
      const double target = cruise_limited(blind ? c.v_centre_limit : c.v_normal, in);
      const bool planned = c.cruise && in.cruise_valid && in.cruise_accel > 0.0;
      const double down = (planned ? in.cruise_accel : c.a_slow_down) * in.dt_s;
      const double up = (planned ? (in.cruise_accel < c.cruise_speed_up ? in.cruise_accel : c.cruise_speed_up) : c.a_speed_up) * in.dt_s;
      v_ = v_ > target ? (v_ - down > target ? v_ - down : target) : (v_ + up < target ? v_ + up : target);
      break;
    }
    case CornerState::slow_down: {
      const double d = to_corner.dot(dir);
      out.distance_to_corner = d;
      // Reach v_arrive at the corner: v² = v_a² + 2·a·d.
      const double reach = std::sqrt(v_arrive * v_arrive + 2.0 * c.a_slow_down * (d > 0.0 ? d : 0.0));
      double target = reach < c.v_normal ? reach : c.v_normal;
      if (target < v_arrive) target = v_arrive;
      const double dv = c.a_slow_down * in.dt_s;
      v_ = v_ - dv > target ? v_ - dv : (target < v_ ? target : v_);
      out.override_feedforward = true;
      out.omega_ff = 0.0;
      // An inside corner: the second wall, met a little before Q was expected, pushes back along
      // the travel at least as hard as the first wall holds the tool.
      const bool blocked = !convex && -in.F_x > c.inside_block_ratio * std::abs(in.F_y) && std::abs(in.F_y) > 2.0;
      if (d > 0.0 && !blocked) break;
      // The tool is at the corner: take it from this cycle on.
      state_ = convex ? CornerState::corner : CornerState::inside_turn;
      theta_entry_ = in.tool.theta;
      theta_prev_ = in.tool.theta;
      turned_ = 0.0;
      if (convex) {
        corner_arc(in, out);
      } else {
        inside_turn(in, out);
      }
      break;
    }
    case CornerState::corner:
      corner_arc(in, out);
      break;
    case CornerState::inside_turn:
      inside_turn(in, out);
      break;
    case CornerState::speed_up: {
      const double limit = cruise_limited(c.v_normal, in);
      v_ += c.a_speed_up * in.dt_s;
      if (v_ >= limit) {
        v_ = limit;
        state_ = CornerState::normal;
      }
      break;
    }
  }
  out.turned = turned_;
  out.state = state_;
  out.v_x = v_;
  out.log_contour = std::abs(in.omega_vs) <= c.fast_turn;
  return out;
}

}  // namespace visforce::skills
