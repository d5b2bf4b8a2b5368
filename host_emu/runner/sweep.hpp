#pragma once
// Parameter sweeps (docs/user-guide.md, "Sweeps"): every combination of a grid of scenario
// values over a range of seeds, each one `visforce-emu run` in its own process (lockstep, no
// plots), up to `jobs` at a time. The plan (DIR/sweep_plan.json) lists every run with its
// values, seed, folder and command line; DIR/sweep.csv gets one row per run from its
// summary.json. `--emit-jobs` writes the command lines for another scheduler instead, and
// merge_sweeps() collects the results of such runs afterwards.

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace visforce::emu {

struct SweepAxis {
  std::string key;                  ///< scenario key, as for --set
  std::vector<std::string> values;  ///< TOML values, as for --set
};

struct SweepSpec {
  std::string scenario;
  std::vector<SweepAxis> grid;
  std::uint64_t seed_from = 1, seed_to = 1;
  std::vector<std::string> sets;  ///< fixed overrides for every run
  std::string out_dir;
  int jobs = 0;                   ///< 0: the number of CPUs this process may use
  bool plots = true;
  bool progress = true;
  std::string emu_binary;         ///< the visforce-emu to run (default: this executable)
};

struct SweepRun {
  std::vector<std::string> values;  ///< one per grid axis
  std::uint64_t seed = 0;
  std::string dir;                  ///< relative to the sweep's folder
  std::vector<std::string> argv;    ///< the command line that runs it
};

/// "KEY=V1,V2,..." → axis; throws ScenarioError naming the flag on a malformed one.
SweepAxis parse_sweep_axis(const std::string& text);
/// "A-B" or "A" → [A, B]; throws ScenarioError on a malformed range.
std::pair<std::uint64_t, std::uint64_t> parse_seed_range(const std::string& text);

/// Every combination (the first axis slowest), each over the seeds; the scenario is checked
/// with every value first, so a bad key or value fails before any run.
std::vector<SweepRun> plan_sweep(const SweepSpec& spec);

/// Runs the plan, writes DIR/sweep_plan.json, DIR/sweep.csv and (with plots) DIR/sweep_*.png,
/// prints a table; returns the number of runs that did not produce a summary.
int run_sweep(const SweepSpec& spec);
/// Writes DIR/sweep_plan.json and FILE with one shell command line per run; runs nothing.
void emit_sweep_jobs(const SweepSpec& spec, const std::string& jobs_file);
/// Reads the plans and the runs' summaries of every folder into OUT/sweep.csv (OUT: the first
/// folder); returns the number of planned runs without a summary (listed on stderr).
int merge_sweeps(const std::vector<std::string>& dirs, const std::string& out_dir, bool plots);

}  // namespace visforce::emu
