// Sweeps (runner/sweep.hpp): the grid and seed syntax, the plan (every combination, the first
// axis slowest, each over the seeds), its errors before any run, and a real four-run sweep of
// visforce-emu in parallel, then the same plan emitted as command lines, run by a shell and
// merged (sweep-merge) into the same rows.

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "runner/process_pool.hpp"
#include "runner/scenario.hpp"
#include "runner/sweep.hpp"
#include "runner_test_util.hpp"

namespace visforce::test {
namespace {

using emu::SweepSpec;

TEST(SweepGrid, ParsesKeysValuesAndSeedRanges) {
  const emu::SweepAxis a = emu::parse_sweep_axis("task.x.velocity=25,50,75");
  EXPECT_EQ(a.key, "task.x.velocity");
  EXPECT_EQ(a.values, (std::vector<std::string>{"25", "50", "75"}));
  // A TOML array or a string with commas is one value.
  EXPECT_EQ(emu::parse_sweep_axis("plant.camera.window=[64,64],[32,48]").values,
            (std::vector<std::string>{"[64,64]", "[32,48]"}));
  EXPECT_EQ(emu::parse_sweep_axis("scenario.description=\"a,b\",c").values, (std::vector<std::string>{"\"a,b\"", "c"}));
  EXPECT_THROW(emu::parse_sweep_axis("task.x.velocity"), emu::ScenarioError);
  EXPECT_THROW(emu::parse_sweep_axis("=1,2"), emu::ScenarioError);
  EXPECT_THROW(emu::parse_sweep_axis("k=1,,2"), emu::ScenarioError);
  EXPECT_EQ(emu::parse_seed_range("3-7"), (std::pair<std::uint64_t, std::uint64_t>{3, 7}));
  EXPECT_EQ(emu::parse_seed_range("4"), (std::pair<std::uint64_t, std::uint64_t>{4, 4}));
  for (const char* bad : {"7-3", "a-b", "1-", "-2", "1-2-3", ""}) EXPECT_THROW(emu::parse_seed_range(bad), emu::ScenarioError) << bad;
}

SweepSpec two_by_two(const std::string& out) {
  SweepSpec s;
  s.scenario = scenario_path("sine_feedforward");
  s.grid = {emu::parse_sweep_axis("task.x.velocity=25,50"), emu::parse_sweep_axis("runner.can_bitrate=1e6,5e5")};
  s.seed_from = 1;
  s.seed_to = 2;
  s.sets = {"scenario.duration_s=1.5"};
  s.out_dir = out;
  s.emu_binary = VISFORCE_EMU_BINARY;
  s.plots = false;
  s.progress = false;
  return s;
}

TEST(SweepPlan, EveryCombinationOverTheSeedsTheFirstAxisSlowest) {
  const auto runs = emu::plan_sweep(two_by_two("/tmp/unused"));
  ASSERT_EQ(runs.size(), 8u);
  EXPECT_EQ(runs[0].values, (std::vector<std::string>{"25", "1e6"}));
  EXPECT_EQ(runs[0].seed, 1u);
  EXPECT_EQ(runs[1].seed, 2u);
  EXPECT_EQ(runs[2].values, (std::vector<std::string>{"25", "5e5"}));
  EXPECT_EQ(runs[4].values, (std::vector<std::string>{"50", "1e6"}));
  EXPECT_EQ(runs[7].values, (std::vector<std::string>{"50", "5e5"}));
  const std::vector<std::string>& a = runs[7].argv;
  EXPECT_EQ(a[0], VISFORCE_EMU_BINARY);
  EXPECT_EQ(a[1], "run");
  auto has = [&](const std::string& x) { return std::find(a.begin(), a.end(), x) != a.end(); };
  EXPECT_TRUE(has("task.x.velocity=50") && has("runner.can_bitrate=5e5") && has("scenario.duration_s=1.5") && has("--no-plots"));
  EXPECT_EQ(runs[7].dir, "runs/0007_velocity-50_can_bitrate-5e5_seed2");
}

TEST(SweepPlan, ABadKeyOrValueFailsBeforeAnyRunNamingIt) {
  SweepSpec s = two_by_two("/tmp/unused");
  s.grid[1] = emu::parse_sweep_axis("task.x.velocityy=1");
  try {
    emu::plan_sweep(s);
    FAIL() << "no error";
  } catch (const emu::ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find("--grid task.x.velocityy=1"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("unknown field"), std::string::npos) << e.what();
  }
  s.grid[1] = emu::parse_sweep_axis("task.x.velocity=5O");
  EXPECT_THROW(emu::plan_sweep(s), emu::ScenarioError);  // the same key twice
  s.grid[1] = emu::parse_sweep_axis("runner.can_bitrate=1e12");
  EXPECT_THROW(emu::plan_sweep(s), emu::ScenarioError);
}

TEST(SweepShell, QuotesWhatTheShellWouldSplit) {
  EXPECT_EQ(emu::shell_quote("task.x.velocity=25"), "task.x.velocity=25");
  EXPECT_EQ(emu::shell_quote("plant.camera.window=[64,64]"), "'plant.camera.window=[64,64]'");
  EXPECT_EQ(emu::shell_quote("it's"), "'it'\\''s'");
  EXPECT_EQ(emu::shell_quote(""), "''");
}

std::vector<std::string> csv_lines(const std::string& path) { return lines_of(read_file(path)); }

TEST(SweepRun, FourRunsInParallelThenTheSamePlanEmittedRunAndMerged) {
  const std::string dir = temp_run_dir("sweep");
  SweepSpec s = two_by_two(dir);
  s.grid.pop_back();  // velocity 25, 50 over seeds 1-2: four runs
  s.jobs = 2;
  EXPECT_EQ(emu::run_sweep(s), 0);
  const auto rows = csv_lines(dir + "/sweep.csv");
  ASSERT_EQ(rows.size(), 5u);
  EXPECT_EQ(rows[0].rfind("task.x.velocity,seed,outcome,reason,force_mean_N,force_max_abs_error_N,", 0), 0u) << rows[0];
  EXPECT_EQ(rows[1].rfind("25,1,", 0), 0u) << rows[1];
  EXPECT_EQ(rows[4].rfind("50,2,", 0), 0u) << rows[4];
  for (std::size_t i = 1; i < rows.size(); ++i) {
    EXPECT_EQ(rows[i].find("missing"), std::string::npos) << rows[i];
    EXPECT_NE(rows[i].find("time limit"), std::string::npos) << rows[i];  // 1.5 s: the task does not finish
  }
  // The plan emitted for another scheduler, run by a shell, merged: the same rows but the wall
  // time (and its runs' folders).
  const std::string dir2 = temp_run_dir("sweep_jobs");
  s.out_dir = dir2;
  emu::emit_sweep_jobs(s, dir2 + ".jobs");
  EXPECT_EQ(csv_lines(dir2 + ".jobs").size(), 4u);
  EXPECT_EQ(std::system(("sh -e '" + dir2 + ".jobs'").c_str()), 0);
  EXPECT_EQ(emu::merge_sweeps({dir2}, dir2, false), 0);
  const auto merged = csv_lines(dir2 + "/sweep.csv");
  ASSERT_EQ(merged.size(), rows.size());
  auto without_wall = [](const std::string& l) { return l.substr(0, l.rfind(',', l.rfind(',') - 1)); };
  for (std::size_t i = 0; i < rows.size(); ++i) {
    if (i > 0) {
      EXPECT_EQ(without_wall(merged[i]), without_wall(rows[i]));
    }
  }
  // A folder missing a run is reported, not silently merged.
  std::filesystem::remove_all(dir2 + "/runs/0003_velocity-50_seed2");
  EXPECT_EQ(emu::merge_sweeps({dir2}, dir2, false), 1);
  EXPECT_NE(read_file(dir2 + "/sweep.csv").find("missing"), std::string::npos);
  std::filesystem::remove_all(dir);
  std::filesystem::remove_all(dir2);
  std::filesystem::remove(dir2 + ".jobs");
}

}  // namespace
}  // namespace visforce::test
