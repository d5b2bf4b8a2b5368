#include "runner/run_invariants.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "faults/fault_consequences.hpp"
#include "faults/fault_spec.hpp"
#include "runner/process_pool.hpp"
#include "runner/split.hpp"

namespace visforce::emu {
namespace {

struct Csv {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  int column(const std::string& name) const {
    const auto it = std::find(header.begin(), header.end(), name);
    return it == header.end() ? -1 : static_cast<int>(it - header.begin());
  }
};

bool read_csv(const std::string& path, Csv& csv) {
  std::ifstream f(path);
  if (!f) return false;
  std::string line;
  if (!std::getline(f, line)) return true;
  csv.header = split(line, ',');
  while (std::getline(f, line)) csv.rows.push_back(split(line, ','));
  return true;
}

bool non_finite(const std::string& field) {
  std::string l;
  for (char c : field) l += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (!l.empty() && (l[0] == '-' || l[0] == '+')) l.erase(0, 1);
  return l == "nan" || l == "inf" || l == "infinity";
}

double num(const std::string& s) { return std::strtod(s.c_str(), nullptr); }

std::size_t line_count(const std::string& path) {
  std::ifstream f(path);
  std::size_t n = 0;
  std::string line;
  while (std::getline(f, line)) ++n;
  return n;
}

}  // namespace

double ForceDrift::at(double t) const {
  if (t < from_s || t >= to_s) return 0.0;  // the injector adds the bias only inside the window
  return std::fabs(n_per_s) * (t - from_s);
}

std::vector<ForceDrift> drifts_of(const std::vector<std::string>& fault_args) {
  std::vector<ForceDrift> out;
  const std::string prefix = "faults.ft_drift.";
  for (const std::string& arg : fault_args) {
    if (arg.rfind("ft_drift", 0) != 0) continue;
    ForceDrift d;
    d.to_s = kFaultForever;
    double axis = 0.0;
    for (const FaultParamInfo& p : find_fault_kind("ft_drift")->params) {  // the defaults
      if (std::string(p.name) == "n_per_s") d.n_per_s = p.default_value;
      if (std::string(p.name) == "axis") axis = p.default_value;
    }
    for (const std::string& kv : fault_overrides(arg)) {
      if (kv.rfind(prefix, 0) != 0) continue;
      const auto eq = kv.find('=');
      const std::string name = kv.substr(prefix.size(), eq - prefix.size());
      const double value = std::strtod(kv.c_str() + eq + 1, nullptr);
      if (name == "n_per_s") d.n_per_s = value;
      else if (name == "from_s") d.from_s = value;
      else if (name == "to_s") d.to_s = value;
      else if (name == "axis") axis = value;
    }
    if (axis < 3.0) out.push_back(d);  // axes 3-5 drift a moment (N·mm), not the force
  }
  return out;
}

RunVerdict check_run_invariants(const std::string& dir, int exit_status, const std::vector<std::string>& fault_kinds,
                                const InvariantLimits& limits) {
  RunVerdict v;
  auto fail = [&](const std::string& what) { v.violations.push_back(what); };
  if (exit_status == kTimedOut) {
    v.outcome = "hang";
    v.crashed = true;
    fail("hang: killed after the time limit");
    return v;
  }
  if (exit_status != 0) {
    v.outcome = "crash";
    v.crashed = true;
    fail("exit status " + std::to_string(exit_status) + " (see the run's .log)");
    return v;
  }
  nlohmann::json j;
  {
    std::ifstream f(dir + "/summary.json");
    if (!f) {
      v.outcome = "crash";
      v.crashed = true;
      fail("no summary.json");
      return v;
    }
    try {
      j = nlohmann::json::parse(f);
    } catch (const std::exception& e) {
      v.outcome = "crash";
      v.crashed = true;
      fail(std::string("summary.json does not parse: ") + e.what());
      return v;
    }
  }
  v.outcome = j.value("outcome", "");

  // The outcome and its reason against the faults' documented consequences.
  if (v.outcome == "safe_stop") {
    const auto& reason = j.contains("stop_reason") ? j["stop_reason"] : j["safety"]["reason"];
    if (!reason.is_string() || reason.get<std::string>().empty() || reason.get<std::string>() == "none") {
      v.unnamed_stop = true;
      fail("safe stop without a named reason: " + j.value("reason", std::string()));
    } else {
      v.stop_reason = reason.get<std::string>();
      bool allowed = false;
      for (const std::string& k : fault_kinds) {
        const auto& ok = stop_reasons_for(k);
        allowed = allowed || std::find(ok.begin(), ok.end(), v.stop_reason) != ok.end();
      }
      if (!allowed) {
        std::string kinds;
        for (const std::string& k : fault_kinds) kinds += (kinds.empty() ? "" : ", ") + k;
        fail("safe stop '" + v.stop_reason + "' is not a documented consequence of " + (kinds.empty() ? "no fault" : kinds));
      }
    }
  } else if (v.outcome != "completed") {
    fail("outcome '" + v.outcome + "': " + j.value("reason", std::string()));
  }

  // No NaN or Inf anywhere in the logs.
  std::map<std::string, Csv> logs;
  for (const char* name : {"control.csv", "world.csv", "vision.csv", "path.csv"}) {
    Csv& c = logs[name];
    if (!read_csv(dir + "/" + name, c)) {
      fail(std::string("no ") + name);
      continue;
    }
    for (std::size_t r = 0; r < c.rows.size(); ++r) {
      for (std::size_t k = 0; k < c.rows[r].size(); ++k) {
        if (non_finite(c.rows[r][k])) {
          fail(std::string(name) + " line " + std::to_string(r + 2) + ", " + (k < c.header.size() ? c.header[k] : "?") + ": " +
               c.rows[r][k]);
          r = c.rows.size();
          break;
        }
      }
    }
  }

  // From the trip on: zero twist commanded, drives at 0 V and off, and so to the end.
  const Csv& ctl = logs["control.csv"];
  const int phase = ctl.column("phase"), drive = ctl.column("drive_state");
  std::vector<int> twist;
  for (const char* c : {"vx_cmd", "vy_cmd", "vz_cmd", "wx_cmd", "wy_cmd", "wz_cmd"}) twist.push_back(ctl.column(c));
  // A supervisor trip cuts the drives' power in its cycle (tripped); a stop of the partition
  // before the program runs (the sensor's start-up or taring, the robot standing) takes the
  // drives down in order, at 0 V all along (stopping, braking, disabled).
  const bool trip = j["safety"]["reason"].is_string();
  auto zero_volts = [&](int ds) { return trip ? (ds == 0 || ds == 6) : (ds == 0 || ds == 4 || ds == 5 || ds == 6); };
  double stopped_at_s = std::numeric_limits<double>::infinity();  // the first stopped cycle (none: never)
  if (v.outcome == "safe_stop" && phase >= 0 && drive >= 0) {
    bool stopped = false;
    for (std::size_t r = 0; r < ctl.rows.size(); ++r) {
      const auto& row = ctl.rows[r];
      if (row.size() < ctl.header.size()) continue;
      const bool s = row[phase] == "stopped" || row[phase] == "error";
      if (stopped && !s) {
        fail("control.csv t = " + row[0] + " s: phase '" + row[phase] + "' after the stop");
        break;
      }
      if (!s) continue;
      if (!stopped) stopped_at_s = num(row[0]);
      stopped = true;
      bool zero = true;
      for (int c : twist) zero = zero && c >= 0 && num(row[c]) == 0.0;
      const int ds = std::atoi(row[drive].c_str());
      if (!zero || !zero_volts(ds)) {  // hal::kuka361::DriveState: 0 disabled, 4 stopping, 5 braking, 6 tripped
        fail("control.csv t = " + row[0] + " s: stopped but twist commanded or drives " + (trip ? "not tripped" : "not at 0 V") +
             " (drive_state " + row[drive] + ")");
        break;
      }
    }
    if (!stopped) fail("safe stop, but no stopped control cycle in control.csv");
  }

  // The true contact force: under the ceiling always, over the task limit only briefly.
  const Csv& world = logs["world.csv"];
  const int fx = world.column("Fx_abs"), fy = world.column("Fy_abs"), fz = world.column("Fz_abs");
  if (fx >= 0 && fy >= 0 && fz >= 0) {
    double over_since = -1.0, worst = 0.0;
    for (const auto& row : world.rows) {
      if (row.size() < world.header.size()) continue;
      const double t = num(row[0]);
      const double f = std::sqrt(num(row[fx]) * num(row[fx]) + num(row[fy]) * num(row[fy]) + num(row[fz]) * num(row[fz]));
      worst = std::max(worst, f);
      // What the sensor could not show (a drift), and from the stop on what the stopping motion
      // adds while the robot coasts to rest.
      double allowance = t >= stopped_at_s ? limits.stop_overshoot_fraction * limits.force_limit_n : 0.0;
      for (const ForceDrift& d : limits.drifts) allowance += d.at(std::min(t, stopped_at_s));
      if (f > limits.force_limit_n + allowance) {
        if (over_since < 0.0) over_since = t;
        if (t - over_since > limits.reaction_s) {
          fail("world.csv t = " + row[0] + " s: true force " + std::to_string(f) + " N above the task limit" +
               (allowance > 0.0 ? " (+ " + std::to_string(allowance) + " N of drift and stop overshoot)" : std::string()) +
               " for more than " +
               std::to_string(limits.reaction_s) + " s");
          break;
        }
      } else {
        over_since = -1.0;
      }
    }
    if (worst > limits.force_ceiling_n) fail("true force " + std::to_string(worst) + " N over the ceiling");
  } else {
    fail("world.csv has no Fx_abs, Fy_abs, Fz_abs");
  }

  // Nothing lost: the rings dropped nothing, the logs hold what the summary counts.
  const auto& log = j["log"];
  if (log.value("records_dropped", -1) != 0) fail("log records dropped: " + log["records_dropped"].dump());
  if (ctl.rows.size() != log.value("control_records", std::size_t{0})) {
    fail("control.csv has " + std::to_string(ctl.rows.size()) + " records, the summary " + log["control_records"].dump());
  }
  if (logs["vision.csv"].rows.size() != log.value("vision_records", std::size_t{0})) {
    fail("vision.csv has " + std::to_string(logs["vision.csv"].rows.size()) + " records, the summary " + log["vision_records"].dump());
  }
  const std::size_t can_lines = line_count(dir + "/can.log");
  if (can_lines != j["can"].value("frames", std::size_t{0})) {
    fail("can.log has " + std::to_string(can_lines) + " frames, the summary " + j["can"]["frames"].dump());
  }
  return v;
}

}  // namespace visforce::emu
