// Timing monitoring and degradation end to end, in lockstep with injected stage times
// (`timing.inject.<partition>.<stage>_us`, window `timing.inject.from_s` / `to_s`): one control
// overrun is counted and the task completes; two in a row degrade (visible in the summary and
// events.log); five stop with the reason timing_overrun; a slow vision stage makes vision stale
// and the control partition holds or slows down as the policy says, then stops. Also: the
// summary's per-stage statistics against independently computed charges, and the loader's
// checks of the keys.

#include <filesystem>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "runner/cost_model.hpp"
#include "runner/run.hpp"
#include "runner/scenario.hpp"
#include "runner_test_util.hpp"

namespace visforce::test {
namespace {

struct EmuRun {
  emu::RunOutcome out;
  nlohmann::json summary;
  std::string events;
  std::vector<std::string> control;  ///< control.csv lines
};

EmuRun run(const std::string& scenario, const std::vector<std::string>& sets) {
  const std::string dir = temp_run_dir("timing");
  EmuRun r;
  r.out = run_scenario_into(scenario, dir, RunRequest{sets, false, 0, std::nullopt});
  r.summary = nlohmann::json::parse(read_file(dir + "/summary.json"));
  r.events = read_file(dir + "/events.log");
  r.control = lines_of(read_file(dir + "/control.csv"));
  std::filesystem::remove_all(dir);
  return r;
}

// A 1.6 s program, running from about 0.5 s; a control cycle every 10 ms.
constexpr const char* kShort = "test/unit/emu_runner/scenarios/timing_short.toml";

TEST(TimingInjection, NominalRunHasNoOverrunAndStagesWithinBudget) {
  const EmuRun r = run(kShort, {});
  ASSERT_EQ(r.out.outcome, "completed") << r.out.reason;
  const auto& c = r.summary["timing"]["control"];
  EXPECT_EQ(c["overruns"].get<int>(), 0);
  EXPECT_EQ(c["slips"].get<int>(), 0);
  EXPECT_EQ(c["deadline_misses"].get<int>(), 0);
  EXPECT_EQ(c["stage_overruns"].get<int>(), 0);
  EXPECT_EQ(c["level"], "nominal");
  // Charges of cost_model.hpp, computed here from the table: a running cycle with the skill.
  const emu::ControlCostTable t;
  const int running_skill = static_cast<int>(t.kinematics_us + t.force_acquisition_us + t.program_us + t.skill_us +
                                             t.safety_us + t.joint_solve_us + t.drives_us + t.skill_outputs_us +
                                             t.logging_us);
  EXPECT_EQ(running_skill, 380);
  EXPECT_EQ(c["max_us"].get<int>(), running_skill);
  const auto& st = c["stages"];
  EXPECT_EQ(st["kinematics"]["min_us"].get<int>(), 55);
  EXPECT_EQ(st["kinematics"]["count"].get<int>(), c["steps"].get<int>());
  EXPECT_EQ(st["safety"]["count"].get<int>(), r.summary["safety"]["checks"].get<int>());
  EXPECT_EQ(st["hybrid_controller"]["max_us"].get<int>(), 40);
  for (auto it = st.begin(); it != st.end(); ++it) {
    EXPECT_LE(it.value()["max_us"].get<int>(), it.value()["budget_us"].get<int>()) << it.key();
  }
  EXPECT_EQ(r.summary["safety"]["trips"].get<int>(), 0);
  EXPECT_TRUE(r.summary["safety"]["reason"].is_null());
}

TEST(TimingInjection, OneOverrunIsCountedAndTheTaskCompletes) {
  // One cycle (the one released at 1.00 s) gets 1 ms more in its hybrid controller stage.
  const EmuRun r = run(kShort, {"timing.inject.control.hybrid_controller_us=1000", "timing.inject.from_s=1.0",
                             "timing.inject.to_s=1.005"});
  EXPECT_EQ(r.out.outcome, "completed") << r.out.reason;
  const auto& c = r.summary["timing"]["control"];
  EXPECT_EQ(c["overruns"].get<int>(), 1);
  EXPECT_EQ(c["stages"]["hybrid_controller"]["overruns"].get<int>(), 1);
  EXPECT_EQ(c["stages"]["hybrid_controller"]["max_us"].get<int>(), 1040);
  EXPECT_EQ(c["injected_us"].get<int>(), 1000);
  EXPECT_EQ(c["level"], "nominal");
  EXPECT_TRUE(c["degraded_at_s"].is_null());
  EXPECT_NE(r.events.find("1.0000 control overrun"), std::string::npos) << r.events;
  EXPECT_NE(r.events.find("worst stage hybrid_controller 1040 us"), std::string::npos) << r.events;
}

TEST(TimingInjection, TwoInARowDegrade) {
  const EmuRun r = run(kShort, {"timing.inject.control.outputs_us=500", "timing.inject.from_s=1.0", "timing.inject.to_s=1.015"});
  EXPECT_EQ(r.out.outcome, "completed") << r.out.reason;
  const auto& c = r.summary["timing"]["control"];
  EXPECT_EQ(c["overruns"].get<int>(), 2);
  EXPECT_EQ(c["level"], "degraded");  // recovery needs 100 on-time cycles; the program ends first
  EXPECT_NEAR(c["degraded_at_s"].get<double>(), 1.01, 1e-9);
  EXPECT_GT(c["degraded_cycles"].get<int>(), 10);
  EXPECT_NE(r.events.find("control level_change cycle"), std::string::npos);
  EXPECT_NE(r.events.find("nominal -> degraded after 2 consecutive overruns"), std::string::npos) << r.events;
}

TEST(TimingInjection, DegradedHalvesTheTaskSpeed) {
  // sine_feedforward follows the contour at 25 mm/s from about 3.3 s (its lead-in); degraded
  // from 4.01 s to the end at 5 s: 0.99 s at 12.5 mm/s.
  const EmuRun nominal = run("sine_feedforward", {"scenario.duration_s=5"});
  const EmuRun r = run("sine_feedforward", {"scenario.duration_s=5", "timing.inject.control.outputs_us=500",
                                            "timing.inject.from_s=4.0", "timing.inject.to_s=4.015"});
  EXPECT_EQ(r.summary["timing"]["control"]["level"], "degraded");
  // The commanded tangential speed (vx_cmd) of the last cycle: 25 mm/s nominal, half degraded.
  auto last_of = [](const std::vector<std::string>& csv, const std::string& column) {
    std::vector<std::string> head, row;
    auto split = [](const std::string& l) {
      std::vector<std::string> f;
      std::string cur;
      for (char ch : l) {
        if (ch == ',') {
          f.push_back(cur);
          cur.clear();
        } else {
          cur += ch;
        }
      }
      f.push_back(cur);
      return f;
    };
    head = split(csv.front());
    row = split(csv.back());
    for (std::size_t i = 0; i < head.size(); ++i) {
      if (head[i] == column) return std::stod(row[i]);
    }
    return -1.0;
  };
  EXPECT_DOUBLE_EQ(last_of(nominal.control, "vx_cmd"), 25.0);
  EXPECT_DOUBLE_EQ(last_of(r.control, "vx_cmd"), 12.5);
  // The task frame's path length: about 12 mm shorter (0.99 s at half of 25 mm/s).
  EXPECT_LT(last_of(r.control, "path_mm"), last_of(nominal.control, "path_mm") - 8.0);
  // The vision partition reduces with it: every second frame unprocessed.
  EXPECT_GT(r.summary["timing"]["vision"]["frames_skipped"].get<int>(), 8);
  EXPECT_EQ(nominal.summary["timing"]["vision"]["frames_skipped"].get<int>(), 0);
}

TEST(TimingInjection, FiveInARowStopWithTimingOverrun) {
  const EmuRun r = run(kShort, {"timing.inject.control.outputs_us=500", "timing.inject.from_s=1.0"});
  EXPECT_EQ(r.out.outcome, "safe_stop");
  EXPECT_EQ(r.out.reason, "safety: timing_overrun");
  const auto& c = r.summary["timing"]["control"];
  EXPECT_EQ(c["level"], "safe_stop");
  EXPECT_NEAR(c["degraded_at_s"].get<double>(), 1.01, 1e-9);
  EXPECT_NEAR(c["safe_stop_at_s"].get<double>(), 1.04, 1e-9);
  const auto& s = r.summary["safety"];
  EXPECT_EQ(s["reason"], "timing_overrun");
  EXPECT_NEAR(s["time_s"].get<double>(), 1.05, 1e-9);  // the next cycle trips
  EXPECT_NE(r.events.find("safety_trip cycle"), std::string::npos);
  EXPECT_NE(r.events.find("degraded -> safe_stop after 5 consecutive overruns"), std::string::npos) << r.events;
}

TEST(TimingInjection, AControlCycleLongerThanItsPeriodSlips) {
  const EmuRun r = run(kShort, {"timing.inject.control.kinematics_us=12000", "timing.inject.from_s=1.0",
                             "timing.inject.to_s=1.005"});
  const auto& c = r.summary["timing"]["control"];
  EXPECT_EQ(c["slips"].get<int>(), 1);
  EXPECT_EQ(c["deadline_misses"].get<int>(), 1);
  EXPECT_EQ(c["overruns"].get<int>(), 1);
  EXPECT_EQ(r.out.outcome, "completed") << r.out.reason;
}

TEST(TimingInjection, ASlowVisionStageDegradesAndShedsFrames) {
  // 60 ms of ISEF per processed frame from 4 s (sine_feedforward is following the contour):
  // overruns and slips; degraded, every second frame released unprocessed.
  const EmuRun r = run("sine_feedforward", {"scenario.duration_s=6", "timing.inject.vision.isef_scan_us=60000",
                                            "timing.inject.from_s=4.0"});
  const auto& v = r.summary["timing"]["vision"];
  EXPECT_EQ(v["level"], "degraded");
  EXPECT_GE(v["overruns"].get<int>(), 2);
  EXPECT_GT(v["slips"].get<int>(), 0);
  EXPECT_GT(v["frames_skipped"].get<int>(), 5);
  EXPECT_GT(v["stages"]["isef_scan"]["overruns"].get<int>(), 1);
  EXPECT_EQ(r.summary["timing"]["control"]["level"], "nominal");
}

// sine_feedforward: contour following from about 1 s; vision at 25 Hz. A grab of 100 ms from
// 2 s on: every vision cycle overruns and slips the next releases; after five in a row the
// vision partition stops publishing, and the control partition's vision policy takes over.
std::vector<std::string> slow_vision(const std::string& policy) {
  return {"timing.inject.vision.grab_us=100000", "timing.inject.from_s=2.0", "firmware.safety.vision_stale=" + policy,
          "firmware.safety.vision_stop_age_s=0.5", "scenario.duration_s=4"};
}

TEST(TimingInjection, SlowVisionHoldsThenStops) {
  const EmuRun r = run("sine_feedforward", slow_vision("hold"));
  EXPECT_EQ(r.out.outcome, "safe_stop");
  EXPECT_EQ(r.out.reason, "safety: vision_stale");
  const auto& v = r.summary["timing"]["vision"];
  EXPECT_GT(v["overruns"].get<int>(), 4);
  EXPECT_GT(v["slips"].get<int>(), 4);
  EXPECT_EQ(v["level"], "safe_stop");
  EXPECT_GT(v["stages"]["grab"]["overruns"].get<int>(), 4);
  EXPECT_NE(r.events.find("vision not used (hold)"), std::string::npos) << r.events;
  const double trip = r.summary["safety"]["time_s"].get<double>();
  EXPECT_GT(trip, 2.5) << r.events;
  EXPECT_LT(trip, 3.2) << r.events;
}

TEST(TimingInjection, SlowVisionSlowsDownThenStops) {
  const EmuRun r = run("sine_feedforward", slow_vision("slow_down"));
  EXPECT_EQ(r.out.reason, "safety: vision_stale");
  EXPECT_NE(r.events.find("vision not used (slow_down)"), std::string::npos) << r.events;
}

TEST(TimingInjection, StaleVisionStopPolicyStopsAtOnce) {
  const EmuRun hold = run("sine_feedforward", slow_vision("hold"));
  const EmuRun stop = run("sine_feedforward", slow_vision("stop"));
  EXPECT_EQ(stop.out.reason, "safety: vision_stale");
  // Without the hold time before it.
  EXPECT_LT(stop.summary["safety"]["time_s"].get<double>() + 0.4, hold.summary["safety"]["time_s"].get<double>());
}

TEST(TimingInjection, LoaderNamesBadKeys) {
  const std::string path = scenario_path(kShort);
  EXPECT_THROW(emu::load_scenario(path, {"timing.inject.control.no_such_stage_us=5"}), emu::ScenarioError);
  EXPECT_THROW(emu::load_scenario(path, {"timing.inject.control.outputs_us=-5"}), emu::ScenarioError);
  EXPECT_THROW(emu::load_scenario(path, {"timing.inject.from_s=2", "timing.inject.to_s=1"}), emu::ScenarioError);
  EXPECT_THROW(emu::load_scenario(path, {"firmware.safety.vision_stale=maybe"}), emu::ScenarioError);
  const emu::Scenario s = emu::load_scenario(path, {"timing.inject.vision.grab_us=7", "timing.inject.control.safety_us=3"});
  ASSERT_EQ(s.timing.vision_us.size(), 1u);
  EXPECT_EQ(s.timing.vision_us[0].first, "grab");
  EXPECT_EQ(s.timing.control_us[0].first, "safety");
}

}  // namespace
}  // namespace visforce::test
