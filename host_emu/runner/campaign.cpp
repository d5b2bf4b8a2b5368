#include "runner/campaign.hpp"

#include <fnmatch.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "plant/random.hpp"
#include "runner/fault_schedule.hpp"
#include "runner/process_pool.hpp"
#include "runner/run_invariants.hpp"
#include "runner/scenario.hpp"
#include "runner/split.hpp"
#include "runner/whole_file.hpp"

#ifndef VISFORCE_SCENARIOS_DIR
#define VISFORCE_SCENARIOS_DIR "host_emu/scenarios"
#endif

namespace visforce::emu {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;

// Per run: a generator of its own, so that run i is the same whatever N and -j are.
Xoshiro256 run_rng(std::uint64_t seed, std::size_t index) {
  return Xoshiro256(seed * 0x9E3779B97F4A7C15ull + 0xD1B54A32D192ED03ull * (static_cast<std::uint64_t>(index) + 1));
}

}  // namespace

std::vector<std::string> campaign_scenarios(const CampaignSpec& spec) {
  const std::string dir = spec.scenarios_dir.empty() ? std::string(VISFORCE_SCENARIOS_DIR) : spec.scenarios_dir;
  std::vector<std::string> globs = split(spec.scenarios, ',');
  globs.erase(std::remove(globs.begin(), globs.end(), std::string()), globs.end());
  std::vector<std::string> out;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    if (!e.is_regular_file() || e.path().extension() != ".toml") continue;
    const std::string name = e.path().filename().string();
    for (const std::string& g : globs) {
      const std::string pattern = g.find(".toml") == std::string::npos ? g + ".toml" : g;
      if (fnmatch(pattern.c_str(), name.c_str(), 0) == 0) {
        out.push_back(e.path().string());
        break;
      }
    }
  }
  if (ec) throw ScenarioError("campaign: cannot list " + dir + ": " + ec.message());
  std::sort(out.begin(), out.end());
  if (out.empty()) throw ScenarioError("campaign: --scenarios " + spec.scenarios + ": no scenario in " + dir + " matches");
  return out;
}

std::vector<CampaignRunPlan> plan_campaign(const CampaignSpec& spec, const std::vector<std::string>& scenarios,
                                           const std::vector<double>& task_time_s, const std::vector<double>& limit_s) {
  const std::string emu = spec.emu_binary.empty() ? self_executable() : spec.emu_binary;
  std::vector<CampaignRunPlan> plan;
  for (std::size_t i = 0; i < spec.runs; ++i) {
    Xoshiro256 rng = run_rng(spec.seed, i);
    CampaignRunPlan r;
    r.index = i;
    const std::size_t k = std::min(scenarios.size() - 1, static_cast<std::size_t>(rng.uniform() * static_cast<double>(scenarios.size())));
    r.scenario = scenarios[k];
    r.seed = 1 + rng.next() % 1'000'000;
    const int count = 1 + std::min(2, static_cast<int>(rng.uniform() * 3.0));
    for (const ScheduledFault& f : random_fault_schedule(rng, count, task_time_s[k])) {
      r.faults.push_back(f.arg);
      r.kinds.push_back(f.kind);
    }
    char name[32];
    std::snprintf(name, sizeof name, "runs/%06zu", i);
    r.dir = name;
    // Time enough for a fault that holds the task and then lets it go on.
    const double duration = std::max(limit_s[k], 2.0 * task_time_s[k] + 10.0);
    char d[32];
    std::snprintf(d, sizeof d, "%.1f", duration);
    r.argv = {emu, "run", r.scenario, "--out", (fs::path(spec.out_dir) / r.dir).string(), "--no-plots", "--quiet",
              "--seed", std::to_string(r.seed), "--set", std::string("scenario.duration_s=") + d};
    for (const std::string& f : r.faults) r.argv.insert(r.argv.end(), {"--fault", f});
    plan.push_back(std::move(r));
  }
  return plan;
}

int run_campaign(const CampaignSpec& spec) {
  const auto t0 = std::chrono::steady_clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
  if (spec.runs == 0) throw ScenarioError("campaign: --runs must be at least 1");
  const std::vector<std::string> scenarios = campaign_scenarios(spec);
  const std::string emu = spec.emu_binary.empty() ? self_executable() : spec.emu_binary;
  const int jobs = spec.jobs > 0 ? spec.jobs : usable_cpus();
  fs::create_directories(fs::path(spec.out_dir) / "baseline");

  // Each scenario once without faults: its task time places the faults, and it must complete.
  std::vector<double> task_time(scenarios.size(), 0.0), limit(scenarios.size(), 0.0), force_limit(scenarios.size(), 200.0);
  std::vector<ProcessJob> base;
  for (std::size_t k = 0; k < scenarios.size(); ++k) {
    const Scenario s = load_scenario(scenarios[k], {});
    limit[k] = s.runner.duration_s;
    force_limit[k] = s.firmware.force_limit_n;
    const std::string dir = (fs::path(spec.out_dir) / "baseline" / fs::path(scenarios[k]).stem()).string();
    base.push_back({{emu, "run", scenarios[k], "--out", dir, "--no-plots", "--quiet"}, dir + ".log"});
  }
  std::string baseline_failures;
  run_processes(base, jobs, [&](std::size_t k, int code) {
    const std::string dir = base[k].argv[4];
    std::ifstream f(dir + "/summary.json");
    Json j;
    if (code == 0 && f) j = Json::parse(f, nullptr, false);
    if (code != 0 || j.is_discarded() || j.value("outcome", "") != "completed") {
      baseline_failures += "  " + scenarios[k] + ": " + (code != 0 ? "exit " + std::to_string(code) : j.value("outcome", "no summary")) + "\n";
      return;
    }
    task_time[k] = j["sim_time_s"].get<double>();
  }, spec.timeout_s);
  if (!baseline_failures.empty()) {
    throw ScenarioError("campaign: these scenarios do not complete without faults, so no fault can be judged on them "
                        "(see " + spec.out_dir + "/baseline):\n" + baseline_failures);
  }

  const std::vector<CampaignRunPlan> plan = plan_campaign(spec, scenarios, task_time, limit);
  std::vector<ProcessJob> procs;
  for (const CampaignRunPlan& r : plan) {
    fs::remove_all(fs::path(spec.out_dir) / r.dir);
    procs.push_back({r.argv, (fs::path(spec.out_dir) / r.dir).string() + ".log"});
  }
  fs::create_directories(fs::path(spec.out_dir) / "runs");
  std::size_t done = 0, completed = 0, crashes = 0, unnamed = 0, violating = 0;
  std::map<std::string, std::size_t> stops, other_outcomes;
  Json bad = Json::array();
  run_processes(procs, jobs, [&](std::size_t i, int code) {
    const CampaignRunPlan& r = plan[i];
    const std::string dir = (fs::path(spec.out_dir) / r.dir).string();
    const std::size_t k = static_cast<std::size_t>(std::find(scenarios.begin(), scenarios.end(), r.scenario) - scenarios.begin());
    InvariantLimits lim;
    lim.force_limit_n = force_limit[k];
    lim.drifts = drifts_of(r.faults);
    const RunVerdict v = check_run_invariants(dir, code, r.kinds, lim);
    ++done;
    if (v.outcome == "completed") ++completed;
    else if (v.outcome == "safe_stop" && !v.stop_reason.empty()) ++stops[v.stop_reason];
    else ++other_outcomes[v.outcome];
    crashes += v.crashed;
    unnamed += v.unnamed_stop;
    if (!v.violations.empty()) {
      ++violating;
      bad.push_back({{"run", i},
                     {"scenario", fs::path(r.scenario).filename().string()},
                     {"seed", r.seed},
                     {"faults", r.faults},
                     {"outcome", v.outcome},
                     {"stop_reason", v.stop_reason},
                     {"violations", v.violations},
                     {"dir", r.dir},
                     {"command", command_line(r.argv)}});
    } else if (!spec.keep_all) {
      std::error_code ec;
      fs::remove_all(dir, ec);
      fs::remove(dir + ".log", ec);
    }
    if (spec.progress && (done % 10 == 0 || done == plan.size())) {
      std::fprintf(stderr, "[campaign] %zu/%zu runs, %zu violating, %.0f s\n", done, plan.size(), violating, elapsed());
    }
  }, spec.timeout_s);

  Json scen = Json::array();
  for (std::size_t k = 0; k < scenarios.size(); ++k) {
    scen.push_back({{"file", fs::path(scenarios[k]).filename().string()}, {"task_time_s", task_time[k]}});
  }
  Json stop_json = Json::object();
  std::size_t safe_stops = 0;
  for (const auto& [reason, n] : stops) stop_json[reason] = n, safe_stops += n;
  Json other_json = Json::object();
  for (const auto& [o, n] : other_outcomes) other_json[o] = n;
  const Json j = {{"seed", spec.seed},
                  {"runs", plan.size()},
                  {"completed", completed},
                  {"safe_stops", stop_json},
                  {"safe_stops_total", safe_stops},
                  {"other_outcomes", other_json},
                  {"crashes", crashes},
                  {"unnamed_stops", unnamed},
                  {"invariant_violations", violating},
                  {"violating_runs", bad},
                  {"scenarios", scen},
                  {"jobs", jobs},
                  {"wall_time_s", elapsed()}};
  write_whole_file(spec.out_dir + "/campaign.json", j.dump(2) + "\n");

  std::printf("campaign seed %llu: %zu runs on %zu scenarios in %.0f s (%d jobs)\n", static_cast<unsigned long long>(spec.seed),
              plan.size(), scenarios.size(), elapsed(), jobs);
  std::printf("  %-28s %6zu\n", "completed", completed);
  for (const auto& [reason, n] : stops) std::printf("  %-28s %6zu\n", ("safe stop: " + reason).c_str(), n);
  for (const auto& [o, n] : other_outcomes) std::printf("  %-28s %6zu\n", o.c_str(), n);
  std::printf("  crashes %zu, unnamed stops %zu, runs breaking an invariant %zu\n", crashes, unnamed, violating);
  for (const Json& b : bad) {
    std::printf("  run %zu: %s\n    %s\n", b["run"].get<std::size_t>(), b["violations"][0].get<std::string>().c_str(),
                b["command"].get<std::string>().c_str());
  }
  std::printf("  %s/campaign.json\n", spec.out_dir.c_str());
  return static_cast<int>(violating);
}

}  // namespace visforce::emu
