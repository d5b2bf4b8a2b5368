#include "runner/recorder.hpp"

#include <filesystem>
#include <stdexcept>

#include <algorithm>
#include <bit>
#include <charconv>
#include <cmath>

#include "runner/frame_log.hpp"
#include "safety/supervisor.hpp"
#include "tff/task_spec.hpp"
#include "tff/text.hpp"

namespace visforce::emu {

// The exact binary value ±m·2^-shift times 10^precision, rounded to an integer (ties to even) in
// 128-bit arithmetic: m·10^precision < 2^53·2^30.
char* write_fixed(char* p, double v, int precision) {
  static constexpr std::uint64_t kPow10[10] = {1,      10,      100,      1000,      10000,
                                               100000, 1000000, 10000000, 100000000, 1000000000};
  if (!(std::fabs(v) < 1e9) || precision < 0 || precision > 9) {
    return std::to_chars(p, p + 64, v, std::chars_format::fixed, precision).ptr;
  }
  const std::uint64_t bits = std::bit_cast<std::uint64_t>(v);
  const int biased = static_cast<int>((bits >> 52) & 0x7FFu);
  const std::uint64_t frac = bits & ((std::uint64_t{1} << 52) - 1);
  const std::uint64_t m = biased == 0 ? frac : (frac | (std::uint64_t{1} << 52));
  const int shift = biased == 0 ? 1074 : 1075 - biased;  // v = ±m·2^-shift, shift > 22 here
  const unsigned __int128 n = static_cast<unsigned __int128>(m) * kPow10[precision];
  std::uint64_t q = 0;  // the rounded multiple of 10^-precision (< 1e18)
  if (shift < 128) {
    const unsigned __int128 whole = n >> shift;
    const unsigned __int128 rem = n - (whole << shift);
    const unsigned __int128 half = static_cast<unsigned __int128>(1) << (shift - 1);
    q = static_cast<std::uint64_t>(whole);
    if (rem > half || (rem == half && (q & 1u) != 0u)) ++q;
  }  // else v < 2^-127·2^83: rounds to 0
  if ((bits >> 63) != 0u) *p++ = '-';
  const std::uint64_t ip = q / kPow10[precision];
  std::uint64_t fp = q - ip * kPow10[precision];
  p = std::to_chars(p, p + 24, ip).ptr;
  if (precision > 0) {
    *p++ = '.';
    for (int i = precision - 1; i >= 0; --i) {
      p[i] = static_cast<char>('0' + fp % 10u);
      fp /= 10u;
    }
    p += precision;
  }
  return p;
}

namespace {

using partitions::ControlRecord;
using partitions::VisionRecord;
using partitions::VisionResult;

void num(std::string& out, double v, int precision) {
  if (!std::isfinite(v)) {
    out += "nan";
    return;
  }
  char buf[64];
  out.append(buf, write_fixed(buf, v, precision));
}
void num(std::string& out, std::int64_t v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, r.ptr);
}
void sep(std::string& out) { out += ','; }
void time_s(std::string& out, TimeUs t) { num(out, static_cast<double>(t) * 1e-6, 4); }

const char* type_label(std::uint8_t type, std::uint8_t form) {
  using tff::DirectionForm;
  switch (static_cast<DirectionForm>(form)) {
    case DirectionForm::force_vision: return "f+vs";
    case DirectionForm::force_feedforward: return "f+ff";
    case DirectionForm::tracking_feedforward: return "tr+ff";
    case DirectionForm::vision_feedforward: return "vs+ff";
    case DirectionForm::velocity_feedforward: return "v+ff";
    case DirectionForm::force_vision_feedforward: return "f+vs+ff";
    case DirectionForm::plain: break;
  }
  switch (static_cast<tff::ControlType>(type)) {
    case tff::ControlType::velocity: return "v";
    case tff::ControlType::force: return "f";
    case tff::ControlType::vision: return "vs";
    case tff::ControlType::tracking: return "tr";
  }
  return "?";
}

const char* kAxes[6] = {"x", "y", "z", "thx", "thy", "thz"};

// Logged entries further apart than this (mm) are not joined for the path match: the camera
// lost the contour in between (consecutive images lie v·T_vs ≈ 1-3 mm apart).
constexpr double kMaxMatchSegmentMm = 10.0;

// Distance from p to segment ab, and whether the foot lies strictly inside it.
double segment_distance(const Vec2& p, const Vec2& a, const Vec2& b, double& u) {
  const Vec2 d = b - a;
  const double l2 = d.squaredNorm();
  u = l2 > 0.0 ? (p - a).dot(d) / l2 : 0.0;
  const double uc = std::clamp(u, 0.0, 1.0);
  return (a + uc * d - p).norm();
}

}  // namespace

Recorder::Recorder(const std::string& dir, const Scenario& s, const FirmwareSetup& f, partitions::Channels& ch)
    : s_(s),
      f_(f),
      ch_(ch),
      dir_(dir),
      control_(dir + "/control.csv.part"),
      vision_(dir + "/vision.csv.part"),
      path_(dir + "/path.csv.part"),
      world_(dir + "/world.csv.part"),
      can_(dir + "/can.log.part"),
      events_(dir + "/events.log.part"),
      candump_(can_, "vcan0") {
  if (!control_ || !vision_ || !path_ || !world_ || !can_ || !events_) {
    throw ScenarioError("cannot write the outputs into '" + dir + "'");
  }
  control_dt_s_ = 1.0 / f.config.control.rate_hz;
  std::string h = "t_s,phase,subtask,skill";
  for (int i = 1; i <= 6; ++i) h += ",q" + std::to_string(i);
  h += ",x_mm,y_mm,z_mm,ax_rad,ay_rad,az_rad,ee_x_mm,ee_y_mm,ee_z_mm,ee_az_rad,tf_rel_rad";
  for (const char* c : {"Fx", "Fy", "Fz", "Mx", "My", "Mz"}) h += std::string(",") + c + "_raw";
  for (const char* c : {"Fx", "Fy", "Fz", "Mx", "My", "Mz"}) h += std::string(",") + c;
  for (const char* c : {"vx", "vy", "vz", "wx", "wy", "wz"}) h += std::string(",") + c + "_cmd";
  for (const char* a : kAxes) h += std::string(",type_") + a;
  for (const char* a : kAxes) h += std::string(",ff_") + a;
  h += ",ee_omega_z,path_mm,rel_mm,vision_age_ms,vision_gen,joint_scale,flags,drive_state,force_status,events,cost_us,"
       "tool_cx_mm,tool_cy_mm\n";
  control_ << h;
  h = "t_exp_s,t_done_s,seq,frame,subtask,skill,mode,status,n_found,x_p,theta,x_cam_mm";
  for (const char* a : kAxes) h += std::string(",f_") + a;
  for (const char* a : kAxes) h += std::string(",ff_") + a;
  h += ",path_valid,path_x_mm,path_y_mm,path_theta_rad,path_s_mm,kappa,matched,corner_state,corner_x_mm,corner_y_mm,"
       "cam_x_mm,cam_y_mm,cam_az_rad,pose_valid,cost_us\n";
  vision_ << h;
  path_ << "index,s_mm,x_mm,y_mm,theta_rad,t_exp_s\n";
  world_ << "t_s,tool_x_mm,tool_y_mm,tool_z_mm,tool_nom_x_mm,tool_nom_y_mm,cam_x_mm,cam_y_mm,cam_z_mm,axis_x_mm,"
            "axis_y_mm,Fx_abs,Fy_abs,Fz_abs,Fn,Ft,lateral,vertical,path_err_mm,contact_s_mm,kappa_path,powered\n";
}

void Recorder::on_control(const ControlRecord& r) {
  ++stats_.control_records;
  stats_.last_control = r;
  const std::uint32_t cost = r.exec_us;  // up to the logging stage, as the partition measured it
  const bool main = r.phase == partitions::ControlPhase::running && r.subtask == f_.main_subtask;
  // The corrected tool pose (6.15), (6.16) in its vector form: the tool centre deflects along
  // the contact force on the robot by the tool compliance.
  const Pose T_abs_tf = pose_from_xyz_angles(r.abs_tf);
  const Vec3 corrected = T_abs_tf.translation() + T_abs_tf.linear() * r.W_tf.head<3>() * f_.config.tool.compliance_mm_n;
  if (main) {
    const double t = static_cast<double>(r.t_us) * 1e-6;
    if (stats_.main_start_s < 0.0) stats_.main_start_s = t;
    stats_.main_end_s = t;
    stats_.distance_mm = std::max(stats_.distance_mm, r.relative_distance_mm);
    main_times_.push_back(r.t_us);
    if (f_.normal_axis >= 0) {
      const double F = r.W_tf(f_.normal_axis);
      const double e = F - f_.desired_force_n;
      if (stats_.main_samples == 0) stats_.force_min = stats_.force_max = F;
      ++stats_.main_samples;
      stats_.force_sum += F;
      stats_.force_err2 += e * e;
      stats_.force_max_abs_err = std::max(stats_.force_max_abs_err, std::fabs(e));
      stats_.force_min = std::min(stats_.force_min, F);
      stats_.force_max = std::max(stats_.force_max, F);
      // The magnitude of the measured contact force (in an inside corner: the resultant of both walls).
      const double magnitude = r.W_tf.head<3>().norm();
      if (stats_.main_samples == 1) stats_.magnitude_min = stats_.magnitude_max = magnitude;
      stats_.magnitude_min = std::min(stats_.magnitude_min, magnitude);
      stats_.magnitude_max = std::max(stats_.magnitude_max, magnitude);
      const double sense = f_.desired_force_n >= 0.0 ? 1.0 : -1.0;
      if (F * sense < 0.1 * std::fabs(f_.desired_force_n)) stats_.contact_lost_s += control_dt_s_;
    }
    tool_corrected_.emplace_back(corrected.x(), corrected.y());
  }

  std::string& l = line_;
  l.clear();
  time_s(l, r.t_us);
  l += ',';
  l += partitions::to_string(r.phase);
  sep(l);
  num(l, r.subtask);
  sep(l);
  l += partitions::to_string(r.skill);
  for (int i = 0; i < 6; ++i) sep(l), num(l, r.q(i), 6);
  for (int i = 0; i < 3; ++i) sep(l), num(l, r.abs_tf(i), 3);
  for (int i = 3; i < 6; ++i) sep(l), num(l, r.abs_tf(i), 5);
  for (int i = 0; i < 3; ++i) sep(l), num(l, r.abs_ee(i), 3);
  sep(l), num(l, r.abs_ee(5), 5);
  sep(l), num(l, r.tf_rel_angle, 5);
  for (int i = 0; i < 6; ++i) sep(l), num(l, r.W_tf_raw(i), i < 3 ? 3 : 1);
  for (int i = 0; i < 6; ++i) sep(l), num(l, r.W_tf(i), i < 3 ? 3 : 1);
  for (int i = 0; i < 6; ++i) sep(l), num(l, r.V_tf_cmd(i), i < 3 ? 4 : 6);
  for (int i = 0; i < 6; ++i) sep(l), l += type_label(r.dir_type[i], r.dir_form[i]);
  for (int i = 0; i < 6; ++i) {
    sep(l);
    if (r.feedforward_mask & (1u << i)) num(l, r.feedforward(i), 6);
  }
  sep(l), num(l, r.ee_omega_z, 6);
  sep(l), num(l, r.path_length_mm, 3);
  sep(l), num(l, r.relative_distance_mm, 3);
  sep(l);
  if (r.vision_age_us >= 0) num(l, static_cast<double>(r.vision_age_us) * 1e-3, 1);
  sep(l), num(l, r.vision_generation);
  sep(l), num(l, r.joint_scale, 4);
  sep(l), num(l, r.flags);
  sep(l), num(l, r.drive_state);
  sep(l), num(l, r.force_status);
  sep(l);
  for (int i = 0; i < r.event_count && i < partitions::kMaxSkillEvents; ++i) {
    if (i) l += ';';
    num(l, r.event_code[i]);
    l += ':';
    num(l, r.event_value[i], 4);
  }
  sep(l), num(l, cost);
  sep(l), num(l, corrected.x(), 3);
  sep(l), num(l, corrected.y(), 3);
  l += '\n';
  control_ << l;
}

void Recorder::on_vision(const VisionRecord& rec) {
  const VisionResult& r = rec.result;
  ++stats_.vision_records;
  const std::uint32_t cost = rec.exec_us;
  if (r.mode != partitions::VisionMode::none) ++stats_.vision_results;
  if (r.status == partitions::VisionStatus::scan_failed) ++stats_.scan_failures;
  if (r.status == partitions::VisionStatus::no_pose) ++stats_.no_pose;
  std::string& l = line_;
  l.clear();
  time_s(l, r.exposure_us);
  sep(l), time_s(l, r.completed_us);
  sep(l), num(l, r.sequence);
  sep(l), num(l, r.frame_sequence);
  sep(l), num(l, r.subtask);
  sep(l), l += partitions::to_string(r.skill);
  sep(l), l += partitions::to_string(r.mode);
  sep(l), l += partitions::to_string(r.status);
  sep(l), num(l, r.contour.n_found);
  sep(l);
  if (r.contour.valid) num(l, r.contour.x_p, 3);
  sep(l);
  if (r.contour.valid) num(l, r.contour.theta, 5);
  sep(l);
  if (r.contour.valid) num(l, r.contour.x_cam, 3);
  for (int i = 0; i < 6; ++i) {
    sep(l);
    if (r.feature_valid[i]) num(l, r.feature[i], 5);
  }
  for (int i = 0; i < 6; ++i) {
    sep(l);
    if (r.feedforward_valid[i]) num(l, r.feedforward[i], 6);
  }
  sep(l), num(l, r.path.valid ? 1 : 0);
  for (double v : {r.path.x, r.path.y}) {
    sep(l);
    if (r.path.valid) num(l, v, 3);
  }
  sep(l);
  if (r.path.valid) num(l, r.path.theta, 5);
  sep(l);
  if (r.path.valid) num(l, r.path.s, 3);
  sep(l);
  if (r.curvature_valid) num(l, r.curvature, 6);
  sep(l), num(l, r.matched_index);
  sep(l), num(l, r.corner_state);
  sep(l), num(l, r.corner.x(), 3);
  sep(l), num(l, r.corner.y(), 3);
  sep(l), num(l, rec.abs_cam(0), 3);
  sep(l), num(l, rec.abs_cam(1), 3);
  sep(l), num(l, rec.abs_cam(5), 5);
  sep(l), num(l, rec.pose_valid ? 1 : 0);
  sep(l), num(l, cost);
  l += '\n';
  vision_ << l;
  if (frames_ != nullptr) frames_->on_vision(rec);
  if (r.path.valid) {
    ++stats_.path_entries;
    // The match compares the main subtask's tool path with what was logged for it.
    if (r.subtask == f_.main_subtask) logged_path_.emplace_back(r.path.x, r.path.y);
    l.clear();
    num(l, r.path.index);
    sep(l), num(l, r.path.s, 3);
    sep(l), num(l, r.path.x, 3);
    sep(l), num(l, r.path.y, 3);
    sep(l), num(l, r.path.theta, 5);
    sep(l), time_s(l, r.exposure_us);
    l += '\n';
    path_ << l;
  }
}

void Recorder::on_world(const WorldRecord& w) {
  if (std::binary_search(main_times_.begin(), main_times_.end(), w.t_us)) {
    ++stats_.truth_samples;
    if (have_last_tool_) stats_.truth_distance_mm += (w.tool - last_tool_).norm();
    speed_window_.emplace_back(w.t_us, w.tool);
    while (speed_window_.size() > 2 && w.t_us - speed_window_[1].first >= kSpeedWindowUs) speed_window_.pop_front();
    const TimeUs span = w.t_us - speed_window_.front().first;
    if (span >= kSpeedWindowUs) {
      const double v = (w.tool - speed_window_.front().second).norm() / (static_cast<double>(span) * 1e-6);
      if (stats_.speed_samples++ == 0) stats_.speed_min_mm_s = stats_.speed_max_mm_s = v;
      stats_.speed_min_mm_s = std::min(stats_.speed_min_mm_s, v);
      stats_.speed_max_mm_s = std::max(stats_.speed_max_mm_s, v);
    }
    if (f_.normal_axis >= 0 && w.normal_force < 0.1 * std::fabs(f_.desired_force_n)) {
      stats_.truth_contact_lost_s += control_dt_s_;
    }
    stats_.truth_max_normal_force = std::max(stats_.truth_max_normal_force, w.normal_force);
    if (std::isfinite(w.path_error_mm)) {
      stats_.truth_path_max_err = std::max(stats_.truth_path_max_err, std::fabs(w.path_error_mm));
      stats_.truth_path_err2 += w.path_error_mm * w.path_error_mm;
    }
  }
  last_tool_ = w.tool;
  have_last_tool_ = true;
  std::string& l = line_;
  l.clear();
  time_s(l, w.t_us);
  for (const Vec3* v : {&w.tool}) {
    for (int i = 0; i < 3; ++i) sep(l), num(l, (*v)(i), 3);
  }
  sep(l), num(l, w.tool_nominal.x(), 3);
  sep(l), num(l, w.tool_nominal.y(), 3);
  for (int i = 0; i < 3; ++i) sep(l), num(l, w.cam(i), 3);
  sep(l), num(l, w.axis_point.x(), 3);
  sep(l), num(l, w.axis_point.y(), 3);
  for (int i = 0; i < 3; ++i) sep(l), num(l, w.F_abs(i), 3);
  sep(l), num(l, w.normal_force, 3);
  sep(l), num(l, w.tangential_force, 3);
  sep(l), num(l, w.lateral ? 1 : 0);
  sep(l), num(l, w.vertical ? 1 : 0);
  // Empty without a contour to be off (the door): not applicable, unlike a NaN, which is a fault.
  sep(l);
  if (std::isfinite(w.path_error_mm)) num(l, w.path_error_mm, 3);
  sep(l), num(l, w.contact_s, 2);
  sep(l), num(l, w.kappa_path, 6);
  sep(l), num(l, w.powered ? 1 : 0);
  l += '\n';
  world_ << l;
}

void Recorder::drain() {
  {
    rt::SpscRing<ControlRecord, partitions::kControlLogCapacity>::Message m;
    while (ch_.control_log.pop(m)) on_control(m.value);
  }
  {
    rt::SpscRing<VisionRecord, partitions::kVisionLogCapacity>::Message m;
    while (ch_.vision_log.pop(m)) on_vision(m.value);
  }
  {
    rt::SpscRing<WorldRecord, kWorldLogCapacity>::Message m;
    while (world_ring_.pop(m)) on_world(m.value);
  }
  {
    rt::SpscRing<CanLogRecord, kCanLogCapacity>::Message m;
    while (can_ring_.pop(m)) candump_.write(m.value.frame, m.stamp);
  }
  {
    rt::SpscRing<partitions::PartitionEvent, partitions::kEventLogCapacity>::Message m;
    while (ch_.control_events.pop(m)) on_event(m.value);
    while (ch_.vision_events.pop(m)) on_event(m.value);
  }
}

void Recorder::on_event(const partitions::PartitionEvent& e) {
  using partitions::EventKind;
  const bool control = e.partition == 0;
  EventCounts& c = control ? stats_.control_events : stats_.vision_events;
  std::string& l = line_;
  l.clear();
  time_s(l, e.t_us);
  l += control ? " control " : " vision ";
  l += partitions::to_string(e.kind);
  l += " cycle ";
  num(l, static_cast<std::int64_t>(e.cycle));
  switch (e.kind) {
    case EventKind::overrun: {
      ++c.overruns;
      l += ": ";
      num(l, static_cast<std::int64_t>(e.duration_us));
      l += " us > cycle budget ";
      num(l, static_cast<std::int64_t>(e.budget_us));
      l += " us; worst stage ";
      l += control ? rt::to_string(static_cast<rt::ControlStage>(e.worst_stage))
                   : rt::to_string(static_cast<rt::VisionStage>(e.worst_stage));
      l += ' ';
      num(l, static_cast<std::int64_t>(e.worst_stage_us));
      l += " us; consecutive ";
      num(l, static_cast<std::int64_t>(e.consecutive));
      l += ", level ";
      l += rt::to_string(e.level);
      break;
    }
    case EventKind::level_change:
      ++c.level_changes;
      if (e.level == rt::DegradationLevel::degraded && c.degraded_at_s < 0.0) c.degraded_at_s = static_cast<double>(e.t_us) * 1e-6;
      if (e.level == rt::DegradationLevel::safe_stop && c.safe_stop_at_s < 0.0) c.safe_stop_at_s = static_cast<double>(e.t_us) * 1e-6;
      l += ": ";
      l += rt::to_string(e.previous);
      l += " -> ";
      l += rt::to_string(e.level);
      l += " after ";
      num(l, static_cast<std::int64_t>(e.consecutive));
      l += f_.config.timing.judge == rt::TimingJudge::deadline ? " consecutive deadline misses" : " consecutive overruns";
      break;
    case EventKind::safety_trip: {
      ++stats_.trips;
      tff::FixedText<256> text;
      safety::describe(e.trip, text);
      l += ": ";
      l += text.c_str();
      if (stats_.trip_description.empty()) stats_.trip_description = text.c_str();
      break;
    }
    case EventKind::vision_stale:
      ++stats_.vision_stale_events;
      l += ": vision not used (";
      l += safety::to_string(static_cast<safety::VisionUse>(e.value));
      l += ")";
      break;
    case EventKind::vision_fresh: l += ": vision used again"; break;
    case EventKind::deadline_miss:
      ++c.deadline_misses;
      l += ": ended ";
      num(l, static_cast<std::int64_t>(e.duration_us));
      l += " us after its release > period ";
      num(l, static_cast<std::int64_t>(e.budget_us));
      l += " us; consecutive ";
      num(l, static_cast<std::int64_t>(e.consecutive));
      l += ", level ";
      l += rt::to_string(e.level);
      break;
  }
  l += '\n';
  events_ << l;
}

void Recorder::match_paths() {
  if (logged_path_.size() < 2 || tool_corrected_.empty()) return;
  double sum2 = 0.0;
  const std::size_t m = logged_path_.size();
  for (const Vec2& p : tool_corrected_) {
    // The nearest segment of the log (all of them: a log need not be in path order).
    double best = 1e300;
    std::size_t best_j = 0;
    double best_u = 0.0;
    for (std::size_t k = 0; k + 1 < m; ++k) {
      // A segment much longer than the spacing of consecutive images is a gap in the log.
      if ((logged_path_[k + 1] - logged_path_[k]).norm() > kMaxMatchSegmentMm) continue;
      double u = 0.0;
      const double d = segment_distance(p, logged_path_[k], logged_path_[k + 1], u);
      if (d < best) {
        best = d;
        best_j = k;
        best_u = u;
      }
    }
    // Only where the logged path covers the tool: the foot inside the segment, or on a joint
    // with a connected neighbour (not beyond an end of the log or of a piece between gaps).
    if (best > 1e299) continue;
    auto connected = [&](std::size_t k) {
      return k + 1 < m && (logged_path_[k + 1] - logged_path_[k]).norm() <= kMaxMatchSegmentMm;
    };
    const bool inside = (best_u > 0.0 && best_u < 1.0) || (best_u <= 0.0 && best_j > 0 && connected(best_j - 1)) ||
                        (best_u >= 1.0 && connected(best_j + 1));
    if (!inside) continue;
    ++stats_.match_samples;
    stats_.match_max = std::max(stats_.match_max, best);
    sum2 += best * best;
  }
  if (stats_.match_samples > 0) stats_.match_rms = std::sqrt(sum2 / static_cast<double>(stats_.match_samples));
}

void Recorder::finish() {
  drain();
  match_paths();
  stats_.dropped = ch_.control_log.dropped() + ch_.vision_log.dropped() + world_ring_.dropped() + can_ring_.dropped() +
                   ch_.control_events.dropped() + ch_.vision_events.dropped();
  control_.flush();
  vision_.flush();
  path_.flush();
  world_.flush();
  can_.flush();
  events_.flush();
  for (auto* f : {&control_, &vision_, &path_, &world_, &can_, &events_}) {
    if (!*f) throw std::runtime_error("writing the logs into '" + dir_ + "' failed");
    f->close();
  }
  for (const char* name : {"control.csv", "vision.csv", "path.csv", "world.csv", "can.log", "events.log"}) {
    std::filesystem::rename(dir_ + "/" + name + ".part", dir_ + "/" + name);
  }
}

}  // namespace visforce::emu
