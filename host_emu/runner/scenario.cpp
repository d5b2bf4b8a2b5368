#include "runner/scenario.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <set>
#include <sstream>

#include <toml++/toml.h>

#include "safety/limits.hpp"

#include "core/units.hpp"
#include "rt/stage_monitor.hpp"
#include "runner/skill_settings.hpp"

namespace visforce::emu {

namespace {

std::vector<std::string> split_key(const std::string& key) {
  std::vector<std::string> parts;
  std::string cur;
  for (char c : key) {
    if (c == '.') {
      parts.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  parts.push_back(cur);
  return parts;
}

// Reads typed values by dotted key and remembers which keys were read, so that whatever is
// left over can be reported as unknown.
class Reader {
 public:
  Reader(const toml::table& root, std::string origin) : root_(root), origin_(std::move(origin)) {}

  const toml::node* find(const std::string& key) const {
    const toml::node* n = &root_;
    for (const std::string& part : split_key(key)) {
      const toml::table* t = n->as_table();
      if (t == nullptr) return nullptr;
      n = t->get(part);
      if (n == nullptr) return nullptr;
    }
    return n;
  }
  bool has(const std::string& key) const { return find(key) != nullptr; }

  [[noreturn]] void fail(const std::string& key, const std::string& what) const {
    throw ScenarioError(origin_ + ": " + key + ": " + what);
  }

  void number(const std::string& key, double& out) {
    const toml::node* n = use(key);
    if (n == nullptr) return;
    if (auto v = n->value<double>()) {
      out = *v;
    } else {
      fail(key, "expected a number");
    }
  }
  void integer(const std::string& key, int& out) {
    const toml::node* n = use(key);
    if (n == nullptr) return;
    if (auto v = n->value<std::int64_t>()) {
      if (*v < std::numeric_limits<int>::min() || *v > std::numeric_limits<int>::max()) fail(key, "integer out of range");
      out = static_cast<int>(*v);
    } else {
      fail(key, "expected an integer");
    }
  }
  /// A whole number >= 0 (seeds).
  void unsigned_integer(const std::string& key, std::uint64_t& out) {
    const toml::node* n = use(key);
    if (n == nullptr) return;
    const auto v = n->value<std::int64_t>();
    if (!v) fail(key, "expected an integer");
    if (*v < 0) fail(key, "must be >= 0");
    out = static_cast<std::uint64_t>(*v);
  }
  /// `value` (read from `key`) must lie in [lo, hi]; with `nan_ok`, NaN ("the default") passes.
  void range(const std::string& key, double value, double lo, double hi, bool nan_ok = false) const {
    if (nan_ok && std::isnan(value)) return;
    if (!(value >= lo && value <= hi)) {
      std::ostringstream m;
      m << "must be in [" << lo << ", " << hi << "], found " << value;
      fail(key, m.str());
    }
  }
  void boolean(const std::string& key, bool& out) {
    const toml::node* n = use(key);
    if (n == nullptr) return;
    if (auto v = n->value<bool>()) {
      out = *v;
    } else {
      fail(key, "expected true or false");
    }
  }
  void string(const std::string& key, std::string& out) {
    const toml::node* n = use(key);
    if (n == nullptr) return;
    if (auto v = n->value<std::string>()) {
      out = *v;
    } else {
      fail(key, "expected a string");
    }
  }
  std::vector<double> numbers(const std::string& key, std::size_t count) {
    const toml::node* n = use(key);
    std::vector<double> out;
    if (n == nullptr) return out;
    const toml::array* a = n->as_array();
    if (a == nullptr) fail(key, "expected an array of " + std::to_string(count) + " numbers");
    for (const toml::node& e : *a) {
      auto v = e.value<double>();
      if (!v) fail(key, "expected numbers");
      out.push_back(*v);
    }
    if (count != 0 && out.size() != count) {
      fail(key, "expected " + std::to_string(count) + " numbers, found " + std::to_string(out.size()));
    }
    return out;
  }
  void vec3(const std::string& key, Vec3& out) {
    const auto v = numbers(key, 3);
    if (!v.empty()) out = Vec3(v[0], v[1], v[2]);
  }
  void vec2(const std::string& key, Vec2& out) {
    const auto v = numbers(key, 2);
    if (!v.empty()) out = Vec2(v[0], v[1]);
  }
  /// One number for all six joints or a list of six.
  void joints(const std::string& key, JointVec& out) {
    const toml::node* n = find(key);
    if (n == nullptr) return;
    if (n->is_array()) {
      const auto v = numbers(key, 6);
      for (int i = 0; i < 6; ++i) out(i) = v[static_cast<std::size_t>(i)];
    } else {
      double x = 0.0;
      number(key, x);
      out = JointVec::Constant(x);
    }
  }
  /// An array read raw (arrays of arrays); nullptr when absent.
  const toml::array* array(const std::string& key) {
    const toml::node* n = use(key);
    if (n == nullptr) return nullptr;
    const toml::array* a = n->as_array();
    if (a == nullptr) fail(key, "expected an array");
    return a;
  }
  /// Marks a whole table as read (its contents are interpreted elsewhere).
  const toml::table* table(const std::string& key) {
    const toml::node* n = use(key);
    if (n == nullptr) return nullptr;
    const toml::table* t = n->as_table();
    if (t == nullptr) fail(key, "expected a table");
    mark_all(key, *t);
    return t;
  }

  void check_all_read() const {
    std::vector<std::string> unknown;
    collect(root_, "", unknown);
    if (unknown.empty()) return;
    std::string msg = origin_ + ": unknown key";
    msg += unknown.size() > 1 ? "s " : " ";
    for (std::size_t i = 0; i < unknown.size(); ++i) msg += (i ? ", '" : "'") + unknown[i] + "'";
    throw ScenarioError(msg);
  }

 private:
  const toml::node* use(const std::string& key) {
    const toml::node* n = find(key);
    if (n != nullptr) used_.insert(key);
    return n;
  }
  void mark_all(const std::string& prefix, const toml::table& t) {
    for (auto&& [k, v] : t) {
      const std::string key = prefix + "." + std::string(k.str());
      used_.insert(key);
      if (const toml::table* sub = v.as_table()) mark_all(key, *sub);
    }
  }
  void collect(const toml::table& t, const std::string& prefix, std::vector<std::string>& out) const {
    for (auto&& [k, v] : t) {
      const std::string key = prefix.empty() ? std::string(k.str()) : prefix + "." + std::string(k.str());
      if (const toml::table* sub = v.as_table()) {
        collect(*sub, key, out);
      } else if (!used_.count(key)) {
        out.push_back(key);
      }
    }
  }

  const toml::table& root_;
  std::string origin_;
  std::set<std::string> used_;
};

robot::JointSigns joint_signs_from(const std::string& name, const Reader& r, const std::string& key) {
  if (name == "dh") return robot::kDhSigns;
  if (name == "comrade") return robot::kComradeSigns;
  if (name == "orocos") return robot::kOrocosSigns;
  r.fail(key, "expected dh, comrade or orocos, found '" + name + "'");
}

hal::kuka361::JointSigns hardware_signs_from(const std::string& name, const Reader& r, const std::string& key) {
  if (name == "orocos") return hal::kuka361::kOrocosHardwareSigns;
  if (name == "identity") return hal::kuka361::kHardwareSigns;
  r.fail(key, "expected orocos or identity, found '" + name + "'");
}

std::string joint_signs_name(const robot::JointSigns& s) {
  if (s == robot::kComradeSigns) return "comrade";
  if (s == robot::kOrocosSigns) return "orocos";
  return "dh";
}

void read_robot(Reader& r, const std::string& p, RobotSpec& out, bool servo) {
  std::string signs = joint_signs_name(out.joint_signs);
  r.string(p + ".joint_signs", signs);
  out.joint_signs = joint_signs_from(signs, r, p + ".joint_signs");
  std::string hw = out.hardware_signs == hal::kuka361::kHardwareSigns ? "identity" : "orocos";
  r.string(p + ".hardware_signs", hw);
  out.hardware_signs = hardware_signs_from(hw, r, p + ".hardware_signs");
  if (!servo) return;
  const std::string s = p + ".servo";
  r.number(s + ".step_s", out.servo.step_s);
  r.number(s + ".time_constant_s", out.servo.time_constant_s);
  r.number(s + ".delay_s", out.servo.delay_s);
  r.joints(s + ".velocity_limit_rad_s", out.servo.velocity_limit);
  r.joints(s + ".acceleration_limit_rad_s2", out.servo.acceleration_limit);
  r.joints(s + ".backlash_rad", out.servo.backlash);
}

void read_tool(Reader& r, const std::string& p, ToolSpec& out) {
  r.number(p + ".length_mm", out.length_mm);
  r.vec3(p + ".offset_mm", out.offset_mm);
  r.number(p + ".radius_mm", out.contact.radius);
  r.number(p + ".compliance_mm_per_n", out.contact.compliance);
  if (r.has(p + ".stiffness_n_per_mm")) {
    double k = 0.0;
    r.number(p + ".stiffness_n_per_mm", k);
    if (!(k > 0.0)) r.fail(p + ".stiffness_n_per_mm", "must be > 0");
    out.contact.compliance = 1.0 / k;
  }
  r.number(p + ".friction", out.contact.friction);
  r.number(p + ".axial_stiffness_n_per_mm", out.contact.axial_stiffness);
  r.number(p + ".face_radius_mm", out.contact.face_radius);
  r.number(p + ".mass_kg", out.mass_kg);
  r.vec3(p + ".com_mm", out.com_mm);
}

void read_sensor(Reader& r, const std::string& p, SensorSpec& out, bool noise) {
  r.vec3(p + ".position_mm", out.position_mm);
  r.vec3(p + ".rpy_deg", out.rpy_deg);
  if (noise) {
    r.string(p + ".noise", out.noise);
    if (out.noise != "book" && out.noise != "digital" && out.noise != "none") {
      r.fail(p + ".noise", "expected book, digital or none, found '" + out.noise + "'");
    }
  }
}

void read_camera(Reader& r, const std::string& p, CameraSpec& out, bool calibration) {
  r.string(p + ".model", out.model);
  if (out.model != "xc77" && out.model != "xc55bb") r.fail(p + ".model", "expected xc77 or xc55bb");
  r.string(p + ".mounting", out.mounting);
  if (out.mounting != "none" && out.mounting != "over_tool" && out.mounting != "e3" && out.mounting != "e4") {
    r.fail(p + ".mounting", "expected none, over_tool, e3 or e4, found '" + out.mounting + "'");
  }
  r.number(p + ".height_mm", out.height_mm);
  r.number(p + ".offset_mm", out.offset_mm);
  r.number(p + ".azimuth_deg", out.azimuth_deg);
  r.number(p + ".yaw_deg", out.yaw_deg);
  r.number(p + ".pitch_deg", out.pitch_deg);
  r.number(p + ".roll_deg", out.roll_deg);
  r.number(p + ".stiffness_n_per_mm", out.stiffness_n_mm);
  r.number(p + ".f_mm", out.f_mm);
  r.number(p + ".cx", out.cx);
  r.number(p + ".cy", out.cy);
  if (calibration) {
    r.number(p + ".contour_depth_mm", out.contour_depth_mm);
    return;
  }
  const auto win = r.numbers(p + ".window", 2);
  if (!win.empty()) {
    // The emulated grabber holds at most the XC55bb's full 640 × 480 frame.
    r.range(p + ".window", win[0], 8.0, 640.0);
    r.range(p + ".window", win[1], 8.0, 480.0);
    if (win[0] != std::floor(win[0]) || win[1] != std::floor(win[1])) r.fail(p + ".window", "expected whole pixels");
    out.window_w = static_cast<int>(win[0]);
    out.window_h = static_cast<int>(win[1]);
  }
  r.number(p + ".noise_sigma", out.noise_sigma);
  r.boolean(p + ".interlace", out.interlace);
  r.boolean(p + ".draw_tool", out.draw_tool);
  r.boolean(p + ".draw_walls", out.draw_walls);
  r.number(p + ".rate_hz", out.rate_hz);
}

// Inserts `value` at the dotted `key` of `root`, creating tables on the way.
void set_value(toml::table& root, const std::string& key, const std::string& value, const std::string& origin) {
  const std::vector<std::string> parts = split_key(key);
  toml::table* t = &root;
  for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
    toml::node* n = t->get(parts[i]);
    if (n == nullptr) {
      t->insert_or_assign(parts[i], toml::table{});
      n = t->get(parts[i]);
    }
    t = n->as_table();
    if (t == nullptr) throw ScenarioError(origin + ": --set " + key + ": '" + parts[i] + "' is not a table");
  }
  toml::table parsed;
  try {
    parsed = toml::parse("v = " + value);
  } catch (const toml::parse_error&) {
    parsed.insert_or_assign("v", value);  // a bare word: a string
  }
  t->insert_or_assign(parts.back(), *parsed.get("v"));
}

// Values whose nonsense would not fail later but hang a run, overflow a conversion or divide by
// zero: the limits are far outside any real set-up, not tuning.
void check_ranges(const Reader& r, const Scenario& s) {
  const RunnerSpec& n = s.runner;
  r.range("scenario.duration_s", n.duration_s, 1e-3, 1e5);
  r.range("runner.physics_rate_hz", n.physics_rate_hz, 1000.0, 1e6);
  r.range("runner.vision_delay_ms", n.vision_delay_ms, 0.0, 1e4, true);
  r.range("runner.grab_ms", n.grab_ms, 0.0, 1e4, true);
  r.range("runner.can_bitrate", n.can_bitrate, 1e4, 1e6);
  r.range("runner.tail_s", n.tail_s, 0.0, 1e3);
  r.range("runner.host_stall_pause_ms", n.host_stall_pause_ms, 0.0, 1e4);
  r.range("runner.realtime_cpu", n.realtime_cpu, -1, 4095);
  const FirmwareSpec& f = s.firmware;
  r.range("firmware.control_rate_hz", f.control_rate_hz, 1.0, 1e4);
  r.range("firmware.force_filter_hz", f.force_filter_hz, 1e-3, 0.5 * f.control_rate_hz);
  r.range("firmware.tare_samples", f.tare_samples, 1, 65535);
  r.range("firmware.max_missing_samples", f.max_missing_samples, 1, 65535);
  r.range("firmware.max_feature_age_ms", f.max_feature_age_ms, 0.0, 1e6);
  r.range("firmware.startup_timeout_s", f.startup_timeout_s, 1e-3, 1e4);
  r.range("firmware.vision.rate_hz", f.vision_rate_hz, 0.1, 1000.0, true);
  r.range("plant.camera.rate_hz", s.camera.rate_hz, 0.1, 1000.0, true);
  r.range("firmware.vision.n_lines", f.n_lines, 1, 1000);
  r.range("firmware.vision.line_spacing", f.line_spacing, 1, 1000);
  r.range("firmware.vision.search_half_width", f.search_half_width, 1, 1000);
  r.range("firmware.vision.min_points", f.min_points, 1, 1000);
}

// [faults.KIND]: parameters and the window (from_s, to_s), checked against fault_kinds().
FaultsSpec read_faults(const toml::table& t, const Reader& r) {
  FaultsSpec out;
  for (auto&& [k, v] : t) {
    const std::string kind(k.str());
    const std::string key = "faults." + kind;
    const toml::table* ft = v.as_table();
    if (ft == nullptr) r.fail(key, "expected a table of the fault's parameters (docs/user-guide.md, Faults)");
    std::map<std::string, double> params;
    double from_s = 0.0, to_s = kFaultForever;
    for (auto&& [pk, pv] : *ft) {
      const std::string name(pk.str());
      const auto value = pv.value<double>();
      if (!value) r.fail(key + "." + name, "expected a number");
      if (name == "from_s") {
        from_s = *value;
      } else if (name == "to_s") {
        to_s = *value;
      } else {
        params[name] = *value;
      }
    }
    try {
      out.faults.push_back(make_fault(kind, params, from_s, to_s));
    } catch (const FaultError& e) {
      r.fail(key, e.what());
    }
  }
  return out;
}

// [plant.workpiece] keys of the parts from data (outline, dxf, svg, random); each only with its
// types.
void read_part_keys(Reader& r, WorkpieceSpec& w) {
  const std::string p = "plant.workpiece.";
  struct KeyTypes {
    const char* key;
    std::vector<std::string> types;
  };
  static const std::vector<KeyTypes> kOnly = {
      {"segments", {"outline"}},      {"file", {"dxf", "svg"}},        {"layer", {"dxf"}},
      {"units", {"dxf"}},             {"scale_mm_per_unit", {"dxf", "svg"}}, {"path", {"svg"}},
      {"id", {"svg"}},                {"origin", {"dxf", "svg"}},      {"tolerance_mm", {"outline", "dxf", "svg"}},
      {"seed", {"random"}},           {"size_mm", {"random"}},         {"min_tool_path_radius_mm", {"random"}},
      {"feature_spacing_mm", {"random"}}, {"start_straight_mm", {"random"}}};
  for (const KeyTypes& k : kOnly) {
    if (r.has(p + k.key) && std::find(k.types.begin(), k.types.end(), w.type) == k.types.end()) {
      std::string list;
      for (const std::string& t : k.types) list += (list.empty() ? "" : " or ") + t;
      r.fail(p + k.key, "only for type " + list + " (the type is '" + w.type + "')");
    }
  }
  if (const toml::array* a = r.array(p + "segments")) {
    for (std::size_t i = 0; i < a->size(); ++i) {
      const std::string key = p + "segments[" + std::to_string(i) + "]";
      const toml::array* step = (*a)[i].as_array();
      if (step == nullptr || step->empty() || !(*step)[0].is_string()) {
        r.fail(key, "expected [\"line\", length_mm], [\"arc\", radius_mm, turn_deg], [\"corner\", turn_deg] or [\"curve\", forward_mm, left_mm, turn_deg]");
      }
      TurtleStep st;
      st.op = *(*step)[0].value<std::string>();
      st.index = static_cast<int>(i);
      for (std::size_t j = 1; j < step->size(); ++j) {
        const auto v = (*step)[j].value<double>();
        if (!v) r.fail(key, "element " + std::to_string(j) + " of '" + st.op + "' is not a number");
        st.args.push_back(*v);
      }
      w.segments.push_back(std::move(st));
    }
  }
  r.string(p + "file", w.file);
  r.string(p + "layer", w.layer);
  r.string(p + "units", w.units);
  r.number(p + "scale_mm_per_unit", w.scale_mm_per_unit);
  r.string(p + "path", w.path);
  r.string(p + "id", w.id);
  r.string(p + "origin", w.origin);
  r.number(p + "tolerance_mm", w.tolerance_mm);
  r.unsigned_integer(p + "seed", w.seed);
  r.number(p + "size_mm", w.size_mm);
  r.number(p + "min_tool_path_radius_mm", w.min_tool_path_radius_mm);
  r.number(p + "feature_spacing_mm", w.feature_spacing_mm);
  r.number(p + "start_straight_mm", w.start_straight_mm);
  if (w.origin != "start" && w.origin != "file") r.fail(p + "origin", "expected start or file");
  r.range(p + "tolerance_mm", w.tolerance_mm, 1e-9, 10.0);
  r.range(p + "scale_mm_per_unit", w.scale_mm_per_unit, 1e-9, 1e9, true);
  r.range(p + "size_mm", w.size_mm, 200.0, 5000.0);
  r.range(p + "min_tool_path_radius_mm", w.min_tool_path_radius_mm, 1.0, 1000.0);
  r.range(p + "feature_spacing_mm", w.feature_spacing_mm, 0.0, 1000.0);
  r.range(p + "start_straight_mm", w.start_straight_mm, 1.0, 1000.0);
  if (w.type == "outline" && w.segments.empty()) r.fail(p + "segments", "missing (type outline needs its turtle steps)");
  if (w.type == "dxf" && w.file.empty()) r.fail(p + "file", "missing (type dxf needs the DXF file)");
  if (w.type == "svg" && w.file.empty() == w.path.empty()) r.fail(p + "file", "type svg needs either file (an SVG file) or path (path data)");
}

bool is_task_override(const std::string& key) {
  const std::vector<std::string> parts = split_key(key);
  if (parts.size() < 2 || parts[0] != "task") return false;
  return axis_index_from_name(parts[1]) >= 0 || parts[1] == "until" || parts[1] == "timeout_s";
}

}  // namespace

int axis_index_from_name(const std::string& n) {
  static const char* names[6][4] = {{"x", "x", "x", "x"},
                                    {"y", "y", "y", "y"},
                                    {"z", "z", "z", "z"},
                                    {"thx", "θx", "theta_x", "rx"},
                                    {"thy", "θy", "theta_y", "ry"},
                                    {"thz", "θz", "theta_z", "rz"}};
  for (int i = 0; i < 6; ++i) {
    for (const char* s : names[i]) {
      if (n == s) return i;
    }
  }
  return -1;
}

Pose ToolSpec::T_ee_tcp() const {
  // The tool points along the flange axis; its frame's z axis points back to the flange.
  return make_pose(rot_x(3.14159265358979323846), Vec3(0.0, 0.0, length_mm)) * make_pose(Mat3::Identity(), offset_mm);
}

Pose SensorSpec::T_ee_fs() const { return make_pose(rotation_from_angles(rpy_deg * kDeg), position_mm); }

CameraIntrinsics CameraSpec::intrinsics() const {
  CameraIntrinsics c = model == "xc55bb" ? sony_xc55bb() : sony_xc77();
  if (mounting == "e3") {
    const HandEye h = ahead_mounting_e3();
    c.f_mm = h.intrinsics.f_mm;
    c.cx = h.intrinsics.cx;
    c.cy = h.intrinsics.cy;
  } else if (mounting == "e4") {
    const HandEye h = lateral_mounting_e4();
    c.f_mm = h.intrinsics.f_mm;
    c.cx = h.intrinsics.cx;
    c.cy = h.intrinsics.cy;
  }
  if (std::isfinite(f_mm)) c.f_mm = f_mm;
  if (std::isfinite(cx)) c.cx = cx;
  if (std::isfinite(cy)) c.cy = cy;
  if (std::isfinite(rate_hz)) c.frame_rate_hz = rate_hz;
  return c;
}

Pose CameraSpec::T_tool_cam() const {
  Pose T = Pose::Identity();
  if (mounting == "over_tool") {
    T = camera_over_tool(height_mm, offset_mm, azimuth_deg * kDeg) * make_pose(rot_z(yaw_deg * kDeg), Vec3::Zero()) *
        make_pose(rot_x(pitch_deg * kDeg), Vec3::Zero());
  } else if (mounting == "e3") {
    // The printed calibration's end effector frame taken at the tool centre, z up, turned by
    // `azimuth` about the tool axis.
    T = make_pose(rot_z(azimuth_deg * kDeg), Vec3::Zero()) * ahead_mounting_e3().T_ee_cam;
  } else if (mounting == "e4") {
    T = make_pose(rot_z(azimuth_deg * kDeg), Vec3::Zero()) * lateral_mounting_e4().T_ee_cam;
  }
  return T * make_pose(rot_z(roll_deg * kDeg), Vec3::Zero());
}

Pose WorkpieceSpec::T_abs_wp() const { return make_pose(rot_z(yaw_deg * kDeg), position_mm); }

Scenario parse_scenario(const std::string& text, const std::string& origin, const std::vector<std::string>& overrides) {
  toml::table root;
  try {
    root = toml::parse(text, origin);
  } catch (const toml::parse_error& e) {
    std::ostringstream msg;
    msg << origin << ":" << e.source().begin.line << ":" << e.source().begin.column << ": " << e.description();
    throw ScenarioError(msg.str());
  }
  Scenario s;
  s.file = origin;
  for (const std::string& o : overrides) {
    const auto eq = o.find('=');
    if (eq == std::string::npos || eq == 0) throw ScenarioError("--set " + o + ": expected key=value");
    const std::string key = o.substr(0, eq);
    const std::string value = o.substr(eq + 1);
    if (is_task_override(key)) {
      s.task_overrides.emplace_back(key, value);
    } else {
      set_value(root, key, value, origin);
    }
  }

  Reader r(root, origin);
  r.string("scenario.name", s.name);
  r.string("scenario.description", s.description);
  r.string("scenario.book", s.book);
  r.number("scenario.duration_s", s.runner.duration_s);
  r.unsigned_integer("scenario.seed", s.runner.seed);
  if (s.name.empty()) r.fail("scenario.name", "missing");

  r.number("runner.physics_rate_hz", s.runner.physics_rate_hz);
  r.number("runner.vision_delay_ms", s.runner.vision_delay_ms);
  r.number("runner.grab_ms", s.runner.grab_ms);
  r.number("runner.can_bitrate", s.runner.can_bitrate);
  r.number("runner.tail_s", s.runner.tail_s);
  r.number("runner.host_stall_pause_ms", s.runner.host_stall_pause_ms);
  r.integer("runner.realtime_cpu", s.runner.realtime_cpu);
  if (!(s.runner.physics_rate_hz >= 1000.0)) r.fail("runner.physics_rate_hz", "must be at least 1000 Hz");

  read_robot(r, "plant.robot", s.robot, true);
  read_tool(r, "plant.tool", s.tool);
  read_sensor(r, "plant.sensor", s.sensor, true);
  read_camera(r, "plant.camera", s.camera, false);

  WorkpieceSpec& w = s.workpiece;
  r.string("plant.workpiece.type", w.type);
  r.vec3("plant.workpiece.position_mm", w.position_mm);
  r.number("plant.workpiece.yaw_deg", w.yaw_deg);
  r.number("plant.workpiece.turn_deg", w.turn_deg);
  r.number("plant.workpiece.leg_mm", w.leg_mm);
  r.number("plant.workpiece.height_mm", w.height_mm);
  r.boolean("plant.workpiece.table", w.table);
  r.number("plant.workpiece.door_radius_mm", w.door_radius_mm);
  r.number("plant.workpiece.door_stiffness_n_per_mm", w.door_stiffness_n_mm);
  static const char* types[] = {"sine_e1", "constant_curvature_e2", "corner", "rectangle_marker", "circle_marker",
                                "ellipse_marker", "door", "outline", "dxf", "svg", "random", "none"};
  bool known = false;
  for (const char* t : types) known = known || w.type == t;
  if (!known) r.fail("plant.workpiece.type", "unknown workpiece '" + w.type + "'");
  read_part_keys(r, w);

  StartSpec& st = s.start;
  r.string("plant.start.mode", st.mode);
  if (st.mode != "contour" && st.mode != "pose") r.fail("plant.start.mode", "expected contour or pose");
  r.vec2("plant.start.point_wp", st.point_wp);
  r.number("plant.start.s_mm", st.s_mm);
  if (r.has("plant.start.s_mm") && !std::isfinite(st.s_mm)) r.fail("plant.start.s_mm", "must be a finite arc length (mm)");
  r.number("plant.start.standoff_mm", st.standoff_mm);
  r.number("plant.start.tool_height_mm", st.tool_height_mm);
  r.boolean("plant.start.reverse", st.reverse);
  r.vec3("plant.start.tool_position_mm", st.tool_position_mm);
  r.vec3("plant.start.tool_rpy_deg", st.tool_rpy_deg);
  if (r.has("plant.start.q_seed")) {
    st.has_seed = true;
    r.joints("plant.start.q_seed", st.q_seed);
  }

  // The calibration starts as the truth; its tables change what the firmware is told.
  s.calib.robot = s.robot;
  s.calib.tool = s.tool;
  s.calib.sensor = s.sensor;
  s.calib.camera = s.camera;
  read_robot(r, "calibration.robot", s.calib.robot, false);
  read_tool(r, "calibration.tool", s.calib.tool);
  read_sensor(r, "calibration.sensor", s.calib.sensor, false);
  read_camera(r, "calibration.camera", s.calib.camera, true);

  FirmwareSpec& f = s.firmware;
  r.number("firmware.control_rate_hz", f.control_rate_hz);
  r.number("firmware.force_filter_hz", f.force_filter_hz);
  r.integer("firmware.tare_samples", f.tare_samples);
  r.number("firmware.force_limit_n", f.force_limit_n);
  r.number("firmware.moment_limit_nmm", f.moment_limit_nmm);
  r.integer("firmware.max_missing_samples", f.max_missing_samples);
  r.integer("firmware.stuck_gauge_cycles", f.stuck_gauge_cycles);
  if (f.stuck_gauge_cycles < 0 || f.stuck_gauge_cycles > 65535) r.fail("firmware.stuck_gauge_cycles", "must be 0..65535");
  r.number("firmware.max_feature_age_ms", f.max_feature_age_ms);
  r.number("firmware.startup_timeout_s", f.startup_timeout_s);
  r.string("firmware.safety.vision_stale", f.vision_stale);
  if (f.vision_stale != "hold" && f.vision_stale != "slow_down" && f.vision_stale != "stop") {
    r.fail("firmware.safety.vision_stale", "expected hold, slow_down or stop");
  }
  r.number("firmware.safety.vision_slow_scale", f.vision_slow_scale);
  if (!(f.vision_slow_scale > 0.0 && f.vision_slow_scale <= 1.0)) r.fail("firmware.safety.vision_slow_scale", "must be in (0, 1]");
  r.number("firmware.safety.vision_stop_age_s", f.vision_stop_age_s);
  r.number("firmware.safety.vision_end_blind_s", f.vision_end_blind_s);
  if (!(f.vision_end_blind_s >= 0.0)) r.fail("firmware.safety.vision_end_blind_s", "must be >= 0 s (0: never)");
  r.number("firmware.safety.contact_lost_s", f.contact_lost_s);
  r.number("firmware.safety.max_ft_age_ms", f.max_ft_age_ms);
  r.number("firmware.safety.task_speed_mm_s", f.task_speed_mm_s);
  if (!(f.task_speed_mm_s > 0.0 && f.task_speed_mm_s <= safety::kLinearSpeedCeilingMmS)) {
    r.fail("firmware.safety.task_speed_mm_s", "must be in (0, 250] mm/s (the supervisor's ceiling)");
  }
  if (!(f.max_ft_age_ms > 0.0)) r.fail("firmware.safety.max_ft_age_ms", "must be > 0");
  r.integer("firmware.timing.degrade_after", f.degrade_after);
  r.integer("firmware.timing.stop_after", f.stop_after);
  r.integer("firmware.timing.recover_after", f.recover_after);
  r.number("firmware.timing.degraded_speed_scale", f.degraded_speed_scale);
  r.string("firmware.timing.judge", f.timing_judge);
  if (f.timing_judge != "auto" && f.timing_judge != "cycle_budget" && f.timing_judge != "deadline") {
    r.fail("firmware.timing.judge", "expected auto, cycle_budget or deadline");
  }
  {
    rt::DegradationConfig d;
    d.degrade_after = static_cast<std::uint16_t>(std::clamp(f.degrade_after, 0, 65535));
    d.stop_after = static_cast<std::uint16_t>(std::clamp(f.stop_after, 0, 65535));
    d.recover_after = static_cast<std::uint16_t>(std::clamp(f.recover_after, 0, 65535));
    d.degraded_speed_scale = f.degraded_speed_scale;
    if (!d.valid()) r.fail("firmware.timing", "degrade_after must be below stop_after and degraded_speed_scale in (0, 1]");
  }
  r.number("firmware.vision.rate_hz", f.vision_rate_hz);
  r.integer("firmware.vision.n_lines", f.n_lines);
  r.integer("firmware.vision.line_spacing", f.line_spacing);
  r.integer("firmware.vision.search_half_width", f.search_half_width);
  r.integer("firmware.vision.min_points", f.min_points);
  r.number("firmware.vision.max_residual", f.max_residual);
  r.number("firmware.vision.b_isef", f.b_isef);
  r.number("firmware.vision.min_contrast", f.min_contrast);
  r.string("firmware.vision.polarity", f.polarity);
  r.string("firmware.vision.object_side", f.object_side);
  r.boolean("firmware.vision.always_scan_contour", f.always_scan_contour);
  r.boolean("firmware.vision.tls", f.tls);
  if (const toml::table* sk = r.table("firmware.skills")) {
    std::function<void(const toml::table&, const std::string&)> flatten = [&](const toml::table& t, const std::string& pre) {
      for (auto&& [k, v] : t) {
        const std::string key = pre.empty() ? std::string(k.str()) : pre + "." + std::string(k.str());
        if (const toml::table* sub = v.as_table()) {
          flatten(*sub, key);
        } else if (auto b = v.value_exact<bool>()) {
          f.skills.emplace_back(key, *b ? 1.0 : 0.0);
        } else if (auto d = v.value<double>()) {
          f.skills.emplace_back(key, *d);
        } else {
          r.fail("firmware.skills." + key, "expected a number or true/false");
        }
      }
    };
    flatten(*sk, "");
    const std::vector<std::string> skill_keys = skill_setting_keys();
    for (const auto& kv : f.skills) {
      if (std::find(skill_keys.begin(), skill_keys.end(), kv.first) == skill_keys.end()) {
        throw ScenarioError(origin + ": unknown key 'firmware.skills." + kv.first + "' (skill parameters: docs/user-guide.md)");
      }
    }
  }
  if (f.polarity != "dark_to_bright" && f.polarity != "bright_to_dark" && f.polarity != "either") {
    r.fail("firmware.vision.polarity", "expected dark_to_bright, bright_to_dark or either");
  }
  if (f.object_side != "left" && f.object_side != "right") r.fail("firmware.vision.object_side", "expected left or right");

  // [timing.inject]: per-stage injected execution time, keyed by the budgets' stage names.
  const auto read_injection = [&r](const char* partition, const auto& budget, auto& out) {
    for (const rt::StageBudget& stage : budget.stages) {
      const std::string key = std::string("timing.inject.") + partition + "." + stage.name + "_us";
      if (!r.has(key)) continue;
      double us = 0.0;
      r.number(key, us);
      if (!(us >= 0.0 && us <= 1e7)) r.fail(key, "must be in [0, 10 000 000] us");
      out.emplace_back(stage.name, us);
    }
  };
  read_injection("control", rt::kControlBudget, s.timing.control_us);
  read_injection("vision", rt::kVisionBudget, s.timing.vision_us);
  r.number("timing.inject.from_s", s.timing.from_s);
  r.number("timing.inject.to_s", s.timing.to_s);
  if (!(s.timing.from_s >= 0.0)) r.fail("timing.inject.from_s", "must be >= 0");
  if (std::isfinite(s.timing.to_s) && !(s.timing.to_s > s.timing.from_s)) r.fail("timing.inject.to_s", "must be after from_s");

  r.string("task.program", s.task.program);
  r.string("task.main", s.task.main);
  r.number("task.laps", s.task.laps);
  if (r.has("task.laps") && !(s.task.laps > 0.0 && s.task.laps <= 100.0)) r.fail("task.laps", "must be in (0, 100]");
  auto frame_ok = [](const std::string& v) { return v == "tool" || v == "tool_down" || v == "camera"; };
  r.string("task.frame", s.task.frame);
  if (!frame_ok(s.task.frame)) r.fail("task.frame", "expected tool, tool_down or camera");
  if (const toml::table* frames = r.table("task.frames")) {
    for (auto&& [k, v] : *frames) {
      auto origin_name = v.value<std::string>();
      if (!origin_name || !frame_ok(*origin_name)) {
        r.fail("task.frames." + std::string(k.str()), "expected tool, tool_down or camera");
      }
      s.task.frames.emplace_back(std::string(k.str()), *origin_name);
    }
  }
  if (s.task.program.empty()) r.fail("task.program", "missing");
  check_ranges(r, s);
  if (const toml::table* faults = r.table("faults")) s.faults = read_faults(*faults, r);
  r.check_all_read();
  return s;
}

Scenario load_scenario(const std::string& path, const std::vector<std::string>& overrides) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ScenarioError(path + ": cannot read the scenario file");
  std::ostringstream text;
  text << in.rdbuf();
  return parse_scenario(text.str(), path, overrides);
}

}  // namespace visforce::emu
