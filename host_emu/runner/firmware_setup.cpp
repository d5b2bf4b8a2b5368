#include "runner/firmware_setup.hpp"

#include <cmath>
#include <cstdio>

#include "tff/task_parser.hpp"

namespace visforce::emu {

namespace {

double parse_number(const std::string& key, const std::string& value) {
  try {
    std::size_t used = 0;
    const double v = std::stod(value, &used);
    if (used != value.size() || !std::isfinite(v)) throw std::invalid_argument(value);
    return v;
  } catch (const std::exception&) {
    throw ScenarioError("--set " + key + "=" + value + ": expected a number");
  }
}

bool parse_bool(const std::string& key, const std::string& value) {
  if (value == "true") return true;
  if (value == "false") return false;
  throw ScenarioError("--set " + key + "=" + value + ": expected true or false");
}

partitions::TaskFrameOrigin origin_from(const std::string& name) {
  if (name == "camera") return partitions::TaskFrameOrigin::camera;
  if (name == "tool_down") return partitions::TaskFrameOrigin::tool_down;
  return partitions::TaskFrameOrigin::tool;
}

vision::EdgePolarity polarity_from(const std::string& p) {
  if (p == "bright_to_dark") return vision::EdgePolarity::bright_to_dark;
  if (p == "either") return vision::EdgePolarity::either;
  return vision::EdgePolarity::dark_to_bright;
}

double longest_relative_distance(const tff::SubtaskSpec& s) {
  double best = -1.0;
  for (int i = 0; i < s.until.count; ++i) {
    const tff::Comparison& c = s.until.items[i];
    if (c.subject == tff::Subject::relative_distance &&
        (c.op == tff::Comparator::greater || c.op == tff::Comparator::greater_equal)) {
      best = std::max(best, c.value);
    }
  }
  return best;
}

}  // namespace

void apply_task_override(tff::SubtaskSpec& spec, const std::string& key, const std::string& value) {
  // key = task.<axis>.<field> | task.until.<subject> | task.timeout_s
  const std::string rest = key.substr(5);
  const auto dot = rest.find('.');
  const std::string head = rest.substr(0, dot);
  const std::string field = dot == std::string::npos ? "" : rest.substr(dot + 1);
  auto bad = [&](const std::string& why) { throw ScenarioError("--set " + key + ": " + why); };
  if (head == "timeout_s") {
    spec.timeout_s = parse_number(key, value);
  } else if (head == "until") {
    tff::Subject subject;
    if (field == "relative_distance") {
      subject = tff::Subject::relative_distance;
    } else if (field == "time") {
      subject = tff::Subject::elapsed_time;
    } else {
      bad("expected task.until.relative_distance or task.until.time");
    }
    bool found = false;
    for (int i = 0; i < spec.until.count; ++i) {
      if (spec.until.items[i].subject == subject) {
        spec.until.items[i].value = parse_number(key, value);
        found = true;
      }
    }
    if (!found) bad("the main subtask's until-clause has no such comparison");
  } else {
    const int axis = axis_index_from_name(head);
    if (axis < 0) bad("unknown direction '" + head + "'");
    tff::DirectionSpec& d = spec.dir[axis];
    const bool force = d.type == tff::ControlType::force;
    const bool vision = d.type == tff::ControlType::vision || d.shared_vision;
    const bool tracking = d.type == tff::ControlType::tracking;
    if (field == "velocity") {
      if (d.type != tff::ControlType::velocity) bad("not a velocity direction");
      d.velocity = parse_number(key, value);
    } else if (field == "adaptive") {
      if (d.type != tff::ControlType::velocity || axis >= 3) bad("not an axial velocity direction");
      d.adaptive = parse_number(key, value) != 0.0;
    } else if (field == "force") {
      if (!force) bad("not a force direction");
      d.force.setpoint = parse_number(key, value);
    } else if (field == "gain") {
      const double g = parse_number(key, value);
      if (force) {
        d.force.gain = g;
      } else if (d.type == tff::ControlType::vision) {
        d.vision.gain = g;
      } else if (tracking) {
        d.tracking.gain = g;
      } else {
        bad("a velocity direction has no gain");
      }
    } else if (field == "force_gain") {
      if (!force) bad("not a force direction");
      d.force.gain = parse_number(key, value);
    } else if (field == "vision_gain") {
      if (!vision) bad("no vision term");
      d.vision.gain = parse_number(key, value);
    } else if (field == "compliance") {
      if (!force) bad("not a force direction");
      d.force.compliance = parse_number(key, value);
    } else if (field == "feature") {
      if (!vision) bad("no vision term");
      d.vision.setpoint = parse_number(key, value);
    } else if (field == "min_speed") {
      if (!tracking) bad("not a tracking direction");
      d.tracking.min_speed = parse_number(key, value);
    } else if (field == "min_force") {
      if (!tracking) bad("not a tracking direction");
      d.tracking.min_force = parse_number(key, value);
    } else if (field == "feedforward") {
      d.feedforward = parse_bool(key, value);
    } else {
      bad("unknown field '" + field +
          "' (velocity, force, gain, force_gain, vision_gain, compliance, feature, min_speed, min_force, feedforward)");
    }
  }
  for (const tff::DirectionSpec& d : spec.dir) {
    if (!(d.force.gain >= 0.0) || !(d.vision.gain >= 0.0) || !(d.tracking.gain >= 0.0) || !(d.force.compliance >= 0.0)) {
      bad("gains and compliances must be positive");
    }
  }
  const tff::SpecCheck check = tff::validate(spec);
  if (!check.ok()) bad(std::string("the edited subtask is invalid: ") + tff::to_string(check.error));
}

FirmwareSetup make_firmware_setup(const Scenario& s, const ImageWindow& window, double contour_depth_mm,
                                  double lap_path_mm) {
  FirmwareSetup f;
  f.program = std::make_unique<tff::Program>();
  tff::ParseError err;
  if (!tff::parse_program(s.task.program.data(), s.task.program.size(), *f.program, err)) {
    throw ScenarioError(s.file + ": task.program:" + std::to_string(err.pos.line) + ":" +
                        std::to_string(err.pos.column) + ": " + err.message);
  }
  tff::Program& p = *f.program;

  // The main subtask.
  f.main_subtask = p.subtask_count - 1;
  if (!s.task.main.empty()) {
    int found = -1;
    for (int i = 0; i < p.subtask_count; ++i) {
      if (s.task.main == p.subtasks[i].title.c_str()) found = i;
    }
    if (found < 0) {
      try {
        found = std::stoi(s.task.main);
      } catch (const std::exception&) {
        found = -1;
      }
    }
    if (found < 0 || found >= p.subtask_count) throw ScenarioError(s.file + ": task.main: no subtask '" + s.task.main + "'");
    f.main_subtask = found;
  } else {
    double best = -1.0;
    for (int i = 0; i < p.subtask_count; ++i) {
      const double d = longest_relative_distance(p.subtasks[i]);
      if (d > best) {
        best = d;
        f.main_subtask = i;
      }
    }
  }
  tff::SubtaskSpec& main = p.subtasks[f.main_subtask];
  if (std::isfinite(s.task.laps)) {
    if (!(lap_path_mm > 0.0)) throw ScenarioError(s.file + ": task.laps needs a workpiece with an outline");
    if (longest_relative_distance(main) < 0.0) {
      throw ScenarioError(s.file + ": task.laps: the main subtask '" + std::string(main.title.c_str()) +
                          "' has no `until relative distance > ...` to set");
    }
    char value[32];
    std::snprintf(value, sizeof value, "%.3f", s.task.laps * lap_path_mm);
    apply_task_override(main, "task.until.relative_distance", value);
  }
  for (const auto& [key, value] : s.task_overrides) apply_task_override(main, key, value);
  f.main_title = main.title.c_str();
  double largest = 0.0;
  for (int i = 0; i < 3; ++i) {
    const tff::DirectionSpec& d = main.dir[i];
    if (d.type == tff::ControlType::force && (f.normal_axis < 0 || std::fabs(d.force.setpoint) > largest)) {
      f.normal_axis = i;
      largest = std::fabs(d.force.setpoint);
      f.desired_force_n = d.force.setpoint;
    }
  }

  // The configuration: the calibration, not the truth.
  partitions::FirmwareConfig& c = f.config;
  const Calibration& cal = s.calib;
  c.program = f.program.get();
  c.robot.signs = cal.robot.joint_signs;
  c.force.T_ee_fs = cal.sensor.T_ee_fs();
  c.force.calibration.tool.mass_kg = cal.tool.mass_kg;
  c.force.calibration.tool.com_fs = cal.tool.com_mm;
  c.force.filter_cutoff_hz = s.firmware.force_filter_hz;
  c.force.tare_samples = static_cast<std::uint16_t>(std::max(1, s.firmware.tare_samples));
  c.force.max_missing_samples = static_cast<std::uint16_t>(std::max(1, s.firmware.max_missing_samples));
  c.force.force_limit_n = s.firmware.force_limit_n;
  c.force.moment_limit_nmm = s.firmware.moment_limit_nmm;
  // Safety policies and the degradation of both partitions ([firmware.safety], [firmware.timing]).
  const FirmwareSpec& fw = s.firmware;
  c.safety.task.vision.action = fw.vision_stale == "stop"        ? safety::VisionStaleAction::stop
                                : fw.vision_stale == "slow_down" ? safety::VisionStaleAction::slow_down
                                                                 : safety::VisionStaleAction::hold;
  c.safety.task.vision.slow_scale = fw.vision_slow_scale;
  c.safety.task.vision.stop_age_us = static_cast<TimeUs>(std::llround(fw.vision_stop_age_s * 1e6));
  c.safety.task.vision.end_condition_blind_us = static_cast<TimeUs>(std::llround(fw.vision_end_blind_s * 1e6));
  c.safety.task.contact.required = fw.contact_lost_s > 0.0;
  if (fw.contact_lost_s > 0.0) c.safety.task.contact.lost_after_us = static_cast<TimeUs>(std::llround(fw.contact_lost_s * 1e6));
  c.safety.task.max_linear_speed_mm_s = fw.task_speed_mm_s;
  c.safety.supervisor.max_ft_age_us = static_cast<TimeUs>(std::llround(fw.max_ft_age_ms * 1e3));
  rt::DegradationConfig deg;
  deg.degrade_after = static_cast<std::uint16_t>(fw.degrade_after);
  deg.stop_after = static_cast<std::uint16_t>(fw.stop_after);
  deg.recover_after = static_cast<std::uint16_t>(fw.recover_after);
  deg.degraded_speed_scale = fw.degraded_speed_scale;
  c.timing.control = deg;
  c.timing.vision = deg;
  c.tool.T_ee_tcp = cal.tool.T_ee_tcp();
  c.tool.radius_mm = cal.tool.contact.radius;
  c.tool.compliance_mm_n = cal.tool.contact.compliance;
  const CameraIntrinsics ci = cal.camera.intrinsics();
  c.camera.intrinsics.f = ci.f_mm;
  c.camera.intrinsics.mu_p = ci.mu_mm;
  c.camera.intrinsics.c_x = ci.cx;
  c.camera.intrinsics.c_y = ci.cy;
  c.camera.T_ee_cam = cal.tool.T_ee_tcp() * cal.camera.T_tool_cam();
  c.camera.window_u0 = window.u0;
  c.camera.window_v0 = window.v0;
  c.camera.stiffness_n_mm = cal.camera.stiffness_n_mm;
  c.camera.contour_depth_mm = std::isfinite(cal.camera.contour_depth_mm) ? cal.camera.contour_depth_mm : contour_depth_mm;
  const double cam_rate = s.camera.intrinsics().frame_rate_hz;
  c.vision.rate_hz = std::isfinite(s.firmware.vision_rate_hz) ? s.firmware.vision_rate_hz : cam_rate;
  f.vision_period_us = 1e6 / c.vision.rate_hz;
  vision::ScanConfig& sc = c.vision.scan;
  sc.n_lines = s.firmware.n_lines;
  sc.line_spacing = s.firmware.line_spacing;
  sc.search_half_width = s.firmware.search_half_width;
  sc.min_points = s.firmware.min_points;
  sc.max_residual = s.firmware.max_residual;
  sc.use_tls = s.firmware.tls;
  sc.isef.b_isef = s.firmware.b_isef;
  sc.isef.min_contrast = s.firmware.min_contrast;
  sc.isef.polarity = polarity_from(s.firmware.polarity);
  c.vision.object_side = s.firmware.object_side == "right" ? partitions::ObjectSide::right : partitions::ObjectSide::left;
  c.vision.always_scan_contour = s.firmware.always_scan_contour;
  c.control.rate_hz = s.firmware.control_rate_hz;
  c.control.controller.max_feature_age_us = static_cast<TimeUs>(std::llround(s.firmware.max_feature_age_ms * 1000.0));
  c.control.startup_timeout_us = static_cast<TimeUs>(std::llround(s.firmware.startup_timeout_s * 1e6));
  for (int i = 0; i < p.subtask_count; ++i) {
    c.frame_origin[i] = origin_from(s.task.frame);
    for (const auto& [title, origin] : s.task.frames) {
      if (title == p.subtasks[i].title.c_str()) c.frame_origin[i] = origin_from(origin);
    }
  }
  for (const auto& [title, origin] : s.task.frames) {
    bool found = false;
    for (int i = 0; i < p.subtask_count; ++i) found = found || title == p.subtasks[i].title.c_str();
    if (!found) throw ScenarioError(s.file + ": task.frames: no subtask '" + title + "'");
  }

  f.devices.drives.signs = cal.robot.hardware_signs;
  f.devices.schunk.stuck_gauge_cycles = static_cast<std::uint16_t>(s.firmware.stuck_gauge_cycles);
  return f;
}

}  // namespace visforce::emu
