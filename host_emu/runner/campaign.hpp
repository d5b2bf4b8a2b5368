#pragma once
// The seeded random fault campaign (docs/safety.md, "Fault campaign"): every run picks a
// scenario, a seed and one to three faults (runner/fault_schedule.hpp) placed anywhere in the
// task, runs in lockstep as its own `visforce-emu run` process, and is judged on its logs
// (runner/run_invariants.hpp). DIR/campaign.json gets the counts and every violating run with
// the command line that reproduces it.

#include <cstdint>
#include <string>
#include <vector>

namespace visforce::emu {

struct CampaignSpec {
  std::uint64_t runs = 60;
  std::uint64_t seed = 1;
  std::string out_dir;
  int jobs = 0;                      ///< 0: the number of CPUs this process may use
  std::string scenarios = "*";       ///< glob(s) on the file names, comma-separated
  std::string scenarios_dir;         ///< default: the source tree's host_emu/scenarios
  std::string emu_binary;            ///< default: this executable
  double timeout_s = 300.0;          ///< wall time per run before it counts as a hang
  bool keep_all = false;             ///< keep the outputs of runs that kept every invariant
  bool progress = true;
};

struct CampaignRunPlan {
  std::size_t index = 0;
  std::string scenario;              ///< file path
  std::uint64_t seed = 0;
  std::vector<std::string> faults;   ///< --fault arguments
  std::vector<std::string> kinds;
  std::string dir;                   ///< relative to the campaign folder
  std::vector<std::string> argv;
};

/// The runs of a campaign: the same spec gives the same plan. `task_time_s` is each
/// scenario's fault-free task time (in the order of `scenarios`), `limit_s` its time limit.
std::vector<CampaignRunPlan> plan_campaign(const CampaignSpec& spec, const std::vector<std::string>& scenarios,
                                           const std::vector<double>& task_time_s, const std::vector<double>& limit_s);

/// The scenario files matching the spec's globs, sorted; throws ScenarioError if none.
std::vector<std::string> campaign_scenarios(const CampaignSpec& spec);

/// Runs the campaign, writes DIR/campaign.json, prints a table; returns the number of runs that
/// crashed, hung, stopped unnamed or broke an invariant.
int run_campaign(const CampaignSpec& spec);

}  // namespace visforce::emu
