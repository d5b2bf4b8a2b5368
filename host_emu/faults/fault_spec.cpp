#include "faults/fault_spec.hpp"

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <sstream>
#include <system_error>

namespace visforce::emu {

namespace {

constexpr double kBig = 1e9;

// Parameters that must be whole numbers.
bool integral_param(const std::string& name) {
  return name == "count" || name == "frames" || name == "id" || name == "gauge" || name == "axis" || name == "joint" ||
         name == "level";
}

double parse_number(const std::string& text, const std::string& what) {
  if (text.empty()) throw FaultError(what + ": expected a number, found nothing");
  const char* b = text.c_str();
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(b, &end);
  if (end == b || *end != '\0' || errno == ERANGE || !std::isfinite(v)) {
    throw FaultError(what + ": expected a number, found '" + text + "'");
  }
  return v;
}

// The shortest text that reads back as the same double (0.05, not 0.05000000000000000277).
std::string number_text(double v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : s) {
    if (c == sep) {
      out.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  out.push_back(cur);
  return out;
}

}  // namespace

const std::vector<FaultKindInfo>& fault_kinds() {
  static const std::vector<FaultKindInfo> kinds = {
      {"can_drop", "virtual CAN bus (frames on the wire)", "frames lost without a trace",
       {{"rate", 0.05, 0.0, 1.0, "probability that a frame is lost"},
        {"count", 0, 0, kBig, "stop after this many lost frames (0: no limit)"}}},
      {"can_burst", "virtual CAN bus", "consecutive frames lost from the window's start",
       {{"frames", 10, 1, kBig, "frames lost in a row"},
        {"period_s", 0, 0, kBig, "a new burst every period (0: one burst)"}}},
      {"can_delay", "virtual CAN bus", "frames delivered late",
       {{"us", 2000, 0, kBig, "extra delay in µs"}, {"rate", 1.0, 0.0, 1.0, "probability per frame"}}},
      {"can_corrupt", "virtual CAN bus", "frames destroyed on the wire (receivers report a CRC error; error counters rise)",
       {{"rate", 0.05, 0.0, 1.0, "probability per frame"}}},
      {"can_wrong_id", "virtual CAN bus (frames sent by the SCHUNK node)", "sensor replies on a wrong identifier",
       {{"rate", 1.0, 0.0, 1.0, "probability per reply frame"},
        {"id", 0, 0, 0x1FFFFFFF, "the identifier used (0: the sensor's base id with opcode 0xA, which the protocol never uses)"}}},
      {"can_busoff", "virtual CAN bus (the firmware's controller)",
       "the firmware's CAN controller goes bus-off at the window's start; it restarts at the window's end (none: stays off)",
       {}},
      {"ft_saturate", "SCHUNK sensor node (strain gauges)", "one gauge driven to its ADC rail (an overload)",
       {{"gauge", 0, 0, 5, "gauge index SG0..SG5"}}},
      {"ft_drift", "SCHUNK sensor node (strain gauges)", "a bias growing linearly from the window's start",
       {{"n_per_s", 2.0, -1e4, 1e4, "drift rate (N/s; N·mm/s for a moment axis)"},
        {"axis", 2, 0, 5, "0..5: Fx Fy Fz Mx My Mz of the sensor frame"}}},
      {"ft_stuck", "SCHUNK sensor node (strain gauges)", "one gauge frozen at its value at the window's start",
       {{"gauge", 0, 0, 5, "gauge index SG0..SG5"}}},
      {"cam_drop", "camera / frame grabber", "frames lost by the grabber (the vision partition gets no new image)",
       {{"rate", 1.0, 0.0, 1.0, "probability per frame"}}},
      {"cam_black", "camera renderer", "black images (lens cap, lamp off)", {}},
      {"cam_saturated", "camera renderer", "saturated images (glare, iris open)", {}},
      {"cam_occlude", "camera renderer", "the top rows of the image covered by an object",
       {{"fraction", 0.5, 0.0, 1.0, "part of the image height covered"},
        {"level", 0, 0, 255, "grey level of the occluding object"}}},
      {"enc_glitch", "encoder model (motor encoders)", "a joint's encoder reads off by an offset for a short time",
       {{"rad", 0.05, -6.3, 6.3, "offset of the motor-side joint angle (rad, controller joint units)"},
        {"joint", 1, 1, 6, "joint 1..6"},
        {"duration_s", 0.01, 0.0, kBig, "how long (the window's end, when given, ends it earlier)"}}},
  };
  return kinds;
}

const FaultKindInfo* find_fault_kind(const std::string& kind) {
  for (const FaultKindInfo& k : fault_kinds()) {
    if (kind == k.kind) return &k;
  }
  return nullptr;
}

double FaultSpec::param(const std::string& name) const {
  const auto it = params.find(name);
  if (it == params.end()) throw FaultError("fault " + kind + ": no parameter '" + name + "'");
  return it->second;
}

const FaultSpec* FaultsSpec::find(const std::string& kind) const {
  for (const FaultSpec& f : faults) {
    if (f.kind == kind) return &f;
  }
  return nullptr;
}

FaultSpec make_fault(const std::string& kind, const std::map<std::string, double>& params, double from_s, double to_s) {
  const FaultKindInfo* info = find_fault_kind(kind);
  if (info == nullptr) {
    std::string known;
    for (const FaultKindInfo& k : fault_kinds()) known += (known.empty() ? "" : ", ") + std::string(k.kind);
    throw FaultError("unknown fault kind '" + kind + "' (known: " + known + ", overload)");
  }
  FaultSpec f;
  f.kind = kind;
  for (const FaultParamInfo& p : info->params) f.params[p.name] = p.default_value;
  for (const auto& [name, value] : params) {
    const FaultParamInfo* p = nullptr;
    for (const FaultParamInfo& q : info->params) {
      if (name == q.name) p = &q;
    }
    if (p == nullptr) {
      std::string known;
      for (const FaultParamInfo& q : info->params) known += (known.empty() ? "" : ", ") + std::string(q.name);
      throw FaultError("fault " + kind + ": unknown parameter '" + name + "' (" +
                       (known.empty() ? std::string("it takes none") : "known: " + known) + ")");
    }
    if (!std::isfinite(value) || value < p->min || value > p->max) {
      throw FaultError("fault " + kind + ": " + name + " = " + number_text(value) + " is outside [" + number_text(p->min) +
                       ", " + number_text(p->max) + "]");
    }
    if (integral_param(name) && value != std::floor(value)) {
      throw FaultError("fault " + kind + ": " + name + " must be a whole number, found " + number_text(value));
    }
    f.params[name] = value;
  }
  if (std::isnan(from_s) || std::isnan(to_s) || from_s < 0.0 || std::isinf(from_s)) {
    throw FaultError("fault " + kind + ": the window must start at a finite time >= 0 s");
  }
  if (!(to_s > from_s)) {
    throw FaultError("fault " + kind + ": the window ends (" + number_text(to_s) + " s) before it starts (" +
                     number_text(from_s) + " s)");
  }
  f.from_s = from_s;
  f.to_s = to_s;
  return f;
}

std::vector<std::string> fault_overrides(const std::string& arg) {
  std::string body = arg;
  std::string window;
  if (const auto at = body.find('@'); at != std::string::npos) {
    window = body.substr(at + 1);
    body = body.substr(0, at);
    if (window.empty()) throw FaultError("--fault " + arg + ": '@' without a time window (expected @FROM or @FROM-TO)");
  }
  std::string kind = body;
  std::string args;
  if (const auto colon = body.find(':'); colon != std::string::npos) {
    kind = body.substr(0, colon);
    args = body.substr(colon + 1);
    if (args.empty()) throw FaultError("--fault " + arg + ": ':' without parameters");
  }
  if (kind.empty()) throw FaultError("--fault " + arg + ": expected KIND[:ARGS][@FROM[-TO]]");

  double from_s = 0.0, to_s = kFaultForever;
  if (!window.empty()) {
    // A '-' that separates FROM from TO (not a sign: the window's times are >= 0).
    const auto dash = window.find('-', 1);
    from_s = parse_number(window.substr(0, dash), "--fault " + arg + ": window start");
    if (dash != std::string::npos) to_s = parse_number(window.substr(dash + 1), "--fault " + arg + ": window end");
  }

  std::vector<std::string> out;
  if (kind == "overload") {
    // overload:PARTITION.STAGE=US[,PARTITION.STAGE=US...] → the stage monitors' timing keys.
    if (args.empty()) throw FaultError("--fault " + arg + ": overload needs PARTITION.STAGE=US (e.g. overload:control.hybrid_controller=300)");
    for (const std::string& item : split(args, ',')) {
      const auto eq = item.find('=');
      if (eq == std::string::npos) throw FaultError("--fault " + arg + ": expected PARTITION.STAGE=US, found '" + item + "'");
      const std::string stage = item.substr(0, eq);
      const auto dot = stage.find('.');
      if (dot == std::string::npos || dot == 0 || dot + 1 == stage.size() || stage.find('.', dot + 1) != std::string::npos) {
        throw FaultError("--fault " + arg + ": expected PARTITION.STAGE (e.g. control.hybrid_controller), found '" + stage + "'");
      }
      const std::string partition = stage.substr(0, dot);
      if (partition != "control" && partition != "vision") {
        throw FaultError("--fault " + arg + ": the partition is control or vision, found '" + partition + "'");
      }
      const double us = parse_number(item.substr(eq + 1), "--fault " + arg + ": " + stage);
      if (us < 0.0 || us != std::floor(us)) throw FaultError("--fault " + arg + ": " + stage + ": expected whole microseconds >= 0");
      out.push_back("timing.inject." + stage + "_us=" + number_text(us));
    }
    if (!window.empty()) {
      out.push_back("timing.inject.from_s=" + number_text(from_s));
      if (std::isfinite(to_s)) out.push_back("timing.inject.to_s=" + number_text(to_s));
    }
    if (std::isfinite(to_s) && !(to_s > from_s)) throw FaultError("--fault " + arg + ": the window ends before it starts");
    return out;
  }

  const FaultKindInfo* info = find_fault_kind(kind);
  std::map<std::string, double> params;
  if (!args.empty()) {
    const std::vector<std::string> items = split(args, ',');
    for (std::size_t i = 0; i < items.size(); ++i) {
      const std::string& item = items[i];
      const auto eq = item.find('=');
      if (eq == std::string::npos) {
        if (i != 0) throw FaultError("--fault " + arg + ": only the first parameter may be a bare number, found '" + item + "'");
        if (info == nullptr) break;  // make_fault names the unknown kind
        if (info->params.empty()) throw FaultError("--fault " + arg + ": " + kind + " takes no parameters");
        params[info->params.front().name] = parse_number(item, "--fault " + arg + ": " + info->params.front().name);
      } else {
        const std::string name = item.substr(0, eq);
        if (name.empty()) throw FaultError("--fault " + arg + ": a parameter without a name");
        if (params.count(name) != 0) throw FaultError("--fault " + arg + ": " + name + " given twice");
        params[name] = parse_number(item.substr(eq + 1), "--fault " + arg + ": " + name);
      }
    }
  }
  try {
    make_fault(kind, params, from_s, to_s);  // checked here so that the message names the argument
  } catch (const FaultError& e) {
    throw FaultError("--fault " + arg + ": " + e.what());
  }
  out.push_back("faults." + kind + "={}");
  for (const auto& [name, value] : params) out.push_back("faults." + kind + "." + name + "=" + number_text(value));
  if (from_s > 0.0) out.push_back("faults." + kind + ".from_s=" + number_text(from_s));
  if (std::isfinite(to_s)) out.push_back("faults." + kind + ".to_s=" + number_text(to_s));
  return out;
}

std::string fault_kinds_markdown() {
  std::ostringstream o;
  o << "| kind | parameters (default) | injected in | effect |\n|---|---|---|---|\n";
  for (const FaultKindInfo& k : fault_kinds()) {
    o << "| `" << k.kind << "` | ";
    if (k.params.empty()) o << "—";
    for (std::size_t i = 0; i < k.params.size(); ++i) {
      o << (i ? ", " : "") << "`" << k.params[i].name << "` (" << number_text(k.params[i].default_value) << ")";
    }
    o << " | " << k.where << " | " << k.summary << " |\n";
  }
  return o.str();
}

}  // namespace visforce::emu
