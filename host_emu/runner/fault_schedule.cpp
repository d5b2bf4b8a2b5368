#include "runner/fault_schedule.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>

#include "faults/fault_spec.hpp"
#include "rt/stage_monitor.hpp"

namespace visforce::emu {
namespace {

std::string fixed3(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.3f", v);
  return b;
}

std::string value_text(double v, bool integer) {
  if (integer) return std::to_string(static_cast<long long>(std::llround(v)));
  char b[32];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}

double draw(Xoshiro256& rng, double lo, double hi) { return lo + (hi - lo) * rng.uniform(); }

// The stage overload: one stage of one partition, up to three control periods (30 ms) or
// 2.5 vision periods (100 ms) of extra time, which covers ride-through, degradation and stop.
std::string overload_args(Xoshiro256& rng) {
  const bool control = rng.uniform() < 0.5;
  const int n = control ? static_cast<int>(rt::ControlStage::count) : static_cast<int>(rt::VisionStage::count);
  const int stage = std::min(n - 1, static_cast<int>(rng.uniform() * n));
  const char* name = control ? rt::to_string(static_cast<rt::ControlStage>(stage)) : rt::to_string(static_cast<rt::VisionStage>(stage));
  const double us = draw(rng, 0.0, control ? 30'000.0 : 100'000.0);
  return std::string(control ? "control." : "vision.") + name + "=" + value_text(us, true);
}

}  // namespace

CampaignRange campaign_range(const std::string& kind, const std::string& param) {
  const bool integer = param == "gauge" || param == "axis" || param == "joint" || param == "frames" || param == "count" ||
                       param == "id" || param == "level";
  const FaultKindInfo* k = find_fault_kind(kind);
  double lo = 0.0, hi = 1.0;
  if (k != nullptr) {
    for (const FaultParamInfo& p : k->params) {
      if (param == p.name) lo = p.min, hi = p.max;
    }
  }
  // Caps of the unbounded ranges: beyond them a fault only does more of the same.
  if (param == "count") hi = 50;               // lost frames before the fault ends
  if (param == "frames") hi = 100;             // 100 frames ≈ 33 exchanges ≈ 0.33 s of no sample
  if (param == "period_s") hi = 5.0;
  if (param == "us") hi = 20'000.0;            // two control periods late
  if (param == "duration_s") hi = 1.0;
  if (param == "id") hi = 0x7FF;               // the standard (11-bit) identifiers
  // A drift is undetectable from the sensor (docs/safety.md): the campaign keeps it to the
  // default rate, 2 N/s, where the bias stays below the task's force limit over any task here.
  if (kind == "ft_drift" && param == "n_per_s") lo = -2.0, hi = 2.0;
  return {lo, hi, integer};
}

std::vector<ScheduledFault> random_fault_schedule(Xoshiro256& rng, int count, double task_time_s) {
  std::vector<std::string> kinds;
  for (const FaultKindInfo& k : fault_kinds()) kinds.push_back(k.kind);
  kinds.push_back("overload");
  std::vector<ScheduledFault> out;
  std::set<std::string> used;
  count = std::clamp(count, 1, 3);
  while (static_cast<int>(out.size()) < count) {
    const std::string kind = kinds[std::min(kinds.size() - 1, static_cast<std::size_t>(rng.uniform() * static_cast<double>(kinds.size())))];
    if (!used.insert(kind).second) continue;
    ScheduledFault f;
    f.kind = kind;
    std::string args;
    if (kind == "overload") {
      args = overload_args(rng);
    } else {
      for (const FaultParamInfo& p : find_fault_kind(kind)->params) {
        const CampaignRange r = campaign_range(kind, p.name);
        args += (args.empty() ? "" : ",") + std::string(p.name) + "=" + value_text(draw(rng, r.lo, r.hi), r.integer);
      }
    }
    // Anywhere in the task; a third to the end of the run, the others 10 ms to 3 s long.
    f.from_s = std::round(draw(rng, 0.0, task_time_s) * 1000.0) / 1000.0;
    if (rng.uniform() >= 1.0 / 3.0) f.to_s = f.from_s + std::round(draw(rng, 0.01, 3.0) * 1000.0) / 1000.0;
    f.arg = kind + (args.empty() ? "" : ":" + args) + "@" + fixed3(f.from_s) + (f.to_s >= 0.0 ? "-" + fixed3(f.to_s) : "");
    out.push_back(f);
  }
  return out;
}

}  // namespace visforce::emu
