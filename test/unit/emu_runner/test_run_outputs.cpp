// A run's outputs: summary.json with every key the issue lists, the CSV files, can.log in the
// candump format, drops counted, determinism for a seed (byte-identical summaries without the
// two host-time keys, identical logs), the execution-time model.

#include <unistd.h>

#include <algorithm>
#include <filesystem>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "hal/posix/candump.hpp"
#include "runner/recorder.hpp"
#include "runner/run.hpp"
#include "runner/scenario.hpp"
#include "runner_test_util.hpp"

namespace visforce::test {
namespace {

emu::RunOutcome run_short(const std::string& scenario, const std::string& dir, double seconds,
                          std::vector<std::string> sets = {}, std::uint32_t extra_control_us = 0,
                          std::optional<std::uint64_t> seed = std::nullopt) {
  sets.push_back("scenario.duration_s=" + std::to_string(seconds));
  return run_scenario_into(scenario, dir, RunRequest{sets, false, extra_control_us, seed});
}

TEST(RunOutputs, SummaryHasEveryKeyAndTheFilesExist) {
  const std::string dir = temp_run_dir("outputs");
  const emu::RunOutcome r = run_short("corner_force_only", dir, 2.0);
  const nlohmann::json j = nlohmann::json::parse(read_file(dir + "/summary.json"));
  for (const char* k : {"scenario", "outcome", "reason", "sim_time_s", "wall_time_s", "realtime_factor", "distance_mm"}) {
    EXPECT_TRUE(j.contains(k)) << k;
  }
  for (const char* k : {"desired_N", "mean_N", "rms_error_N", "max_abs_error_N", "min_N", "max_N", "contact_lost_s"}) {
    EXPECT_TRUE(j["force"].contains(k)) << k;
  }
  EXPECT_TRUE(j["path"].contains("match_max_error_mm"));
  EXPECT_TRUE(j["path"].contains("match_rms_error_mm"));
  for (const char* part : {"control", "vision"}) {
    for (const char* k : {"steps", "max_us", "mean_us", "deadline_misses"}) EXPECT_TRUE(j["timing"][part].contains(k)) << part << k;
  }
  EXPECT_TRUE(j["can"].contains("frames"));
  EXPECT_TRUE(j["can"].contains("errors"));
  EXPECT_TRUE(j["log"].contains("records_dropped"));
  // 2 s of simulated time: the time limit ends the run before the program finishes.
  EXPECT_EQ(r.outcome, "error");
  EXPECT_NE(r.reason.find("time limit"), std::string::npos) << r.reason;
  EXPECT_EQ(j["timing"]["control"]["steps"].get<int>(), 201);
  EXPECT_EQ(j["log"]["records_dropped"].get<int>(), 0);
  EXPECT_GT(j["can"]["frames"].get<int>(), 400);  // request + two replies per cycle, plus start-up

  // control.csv: a header and one row per control step, every row as wide as the header.
  const auto control = lines_of(read_file(dir + "/control.csv"));
  ASSERT_EQ(control.size(), 1u + 201u);
  const auto fields = [](const std::string& l) { return std::count(l.begin(), l.end(), ',') + 1; };
  for (const auto& l : control) EXPECT_EQ(fields(l), fields(control[0]));
  EXPECT_EQ(control[0].rfind("t_s,phase,subtask,skill,q1", 0), 0u);
  EXPECT_TRUE(std::filesystem::exists(dir + "/vision.csv"));
  EXPECT_TRUE(std::filesystem::exists(dir + "/path.csv"));
  EXPECT_TRUE(std::filesystem::exists(dir + "/world.csv"));
  EXPECT_TRUE(std::filesystem::exists(dir + "/host_timing.json"));
  // can.log: candump -l lines that parse back, in time order, with the SCHUNK ids.
  const auto can = lines_of(read_file(dir + "/can.log"));
  ASSERT_EQ(static_cast<int>(can.size()), j["can"]["frames"].get<int>());
  TimeUs last = -1;
  for (const std::string& l : can) {
    std::string err;
    const auto rec = hal::posix::parse_candump_line(l, &err);
    ASSERT_TRUE(rec.has_value()) << l << ": " << err;
    EXPECT_EQ(rec->iface, "vcan0");
    EXPECT_GE(rec->time_us, last);
    last = rec->time_us;
    EXPECT_EQ(rec->frame.id() & 0x7F0u, 0x200u) << l;  // the sensor's id block (base 0x20)
  }
  std::filesystem::remove_all(dir);
}

TEST(RunOutputs, SameSeedSameSummaryAndLogs) {
  const std::string a = temp_run_dir("det_a"), b = temp_run_dir("det_b"), c = temp_run_dir("det_c");
  const emu::RunOutcome ra = run_short("sine_feedback", a, 4.0, {}, 0, 5);
  const emu::RunOutcome rb = run_short("sine_feedback", b, 4.0, {}, 0, 5);
  const emu::RunOutcome rc = run_short("sine_feedback", c, 4.0, {}, 0, 6);
  EXPECT_EQ(emu::deterministic_summary(ra.summary), emu::deterministic_summary(rb.summary));
  for (const char* f : {"control.csv", "vision.csv", "path.csv", "world.csv", "can.log"}) {
    EXPECT_EQ(read_file(a + "/" + f), read_file(b + "/" + f)) << f;
  }
  // The files on disk carry the same summary, and only the two host keys differ.
  nlohmann::ordered_json ja = nlohmann::ordered_json::parse(read_file(a + "/summary.json"));
  nlohmann::ordered_json jb = nlohmann::ordered_json::parse(read_file(b + "/summary.json"));
  EXPECT_EQ(emu::deterministic_summary(ja), emu::deterministic_summary(jb));
  // Another seed: other noise, other forces.
  EXPECT_NE(emu::deterministic_summary(ra.summary), emu::deterministic_summary(rc.summary));
  for (const auto& d : {a, b, c}) std::filesystem::remove_all(d);
}

TEST(RunOutputs, ChargedExecutionTimeAndDeadlines) {
  const std::string a = temp_run_dir("cost_a"), b = temp_run_dir("cost_b");
  const emu::RunOutcome ra = run_short("corner_force_only", a, 1.0);
  const emu::RunOutcome rb = run_short("corner_force_only", b, 1.0, {}, 9800);
  const auto& ta = ra.summary["timing"]["control"];
  const auto& tb = rb.summary["timing"]["control"];
  EXPECT_EQ(ta["deadline_misses"].get<int>(), 0);
  EXPECT_GT(ta["max_us"].get<double>(), 100.0);
  EXPECT_LT(ta["max_us"].get<double>(), 1000.0);
  EXPECT_NEAR(tb["max_us"].get<double>(), ta["max_us"].get<double>() + 9800.0, 1e-9);
  EXPECT_GT(tb["deadline_misses"].get<int>(), 0);  // running steps now exceed the 10 ms period
  std::filesystem::remove_all(a);
  std::filesystem::remove_all(b);
}

TEST(Recorder, FullRingsDropAndCount) {
  const std::string dir = temp_run_dir("drops");
  const emu::Scenario s = emu::load_scenario(scenario_path("corner_force_only"));
  const emu::FirmwareSetup f = emu::make_firmware_setup(s, emu::ImageWindow{}, -200.0);
  auto ch = std::make_unique<partitions::Channels>();
  emu::Recorder rec(dir, s, f, *ch);
  partitions::ControlRecord r;
  for (int i = 0; i < 200; ++i) {
    r.t_us = 10'000 * i;
    ch->control_log.push(r, r.t_us);
  }
  rec.finish();
  EXPECT_EQ(rec.stats().dropped, 200u - partitions::kControlLogCapacity);
  EXPECT_EQ(rec.stats().control_records, partitions::kControlLogCapacity);
  EXPECT_EQ(lines_of(read_file(dir + "/control.csv")).size(), 1u + partitions::kControlLogCapacity);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace visforce::test
