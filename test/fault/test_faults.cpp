// One closed-loop run per fault kind (lockstep, seeded, short): sine_feedforward (§6.5, vision
// and force contour following at 25 mm/s) shortened to 50 mm of following in the main subtask, which starts at about
// 7.45 s (after a 100 mm lead-in); each fault begins at 7.8 s, during the following. The expected outcomes are in ONE table
// (kExpectations): ride-through where the design allows it, a named safe stop within a stated
// time otherwise. docs/safety.md ("Emulator fault tests") lists the same rows.
//
// Stops come from the control partition's SafetySupervisor: reasons "safety: <TripReason>",
// thresholds of docs/safety.md (F/T sample age 60 ms, vision stop age 2 s, ...).

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "emu_process.hpp"
#include "runner/run.hpp"
#include "runner_test_util.hpp"

namespace visforce::test {
namespace {

constexpr double kFaultAt = 7.8;  // s, in the main subtask (it starts at about 7.45 s, after the 100 mm lead-in)
const char* const kAt = "@7.8";
const char* const kShort = "task.until.relative_distance=50";

enum class Expect { ride_through, safe_stop };

struct Outcome {
  Expect expect;
  const char* reason;  // safe_stop: a part of summary.reason
  double max_stop_s;   // safe_stop: fault start → first control step in phase `stopped`
};

struct Expectation {
  const char* kind;   // the summary's faults.<kind>
  const char* fault;  // the --fault argument (the window kAt is appended)
  Outcome outcome;
  bool slows_down;    // the task slows down or holds before the stop
  const char* why;
};

constexpr Outcome kRide{Expect::ride_through, "", 0.0};
constexpr Outcome stop(const char* reason, double within_s) { return Outcome{Expect::safe_stop, reason, within_s}; }

// clang-format off
const Expectation kExpectations[] = {
  // CAN, on the wire (virtual CAN bus)
  {"can_drop",     "can_drop:rate=1,count=1", kRide, false,
   "one lost F/T reply: the sample held is one cycle older (≈ 20 ms < 60 ms)"},
  {"can_burst",    "can_burst:4",             kRide, false,
   "4 lost frames: a cycle or two without a new sample (< 60 ms)"},
  {"can_burst",    "can_burst:20",            stop("safety: ft_sample_stale", 0.08), false,
   "20 lost frames: the sample ages past 60 ms"},
  {"can_delay",    "can_delay:1000",          kRide, false, "1 ms on request and on reply: within the 5 ms reply deadline"},
  {"can_delay",    "can_delay:4000",          stop("safety: ft_sample_stale", 0.08), false,
   "4 ms each way: every reply misses its 5 ms deadline"},
  {"can_corrupt",  "can_corrupt:0.005",       kRide, false, "0.5 % CRC errors: isolated lost samples; error counters stay low"},
  {"can_corrupt",  "can_corrupt:1",           stop("safety:", 0.08), false, "every frame destroyed"},
  {"can_wrong_id", "can_wrong_id",            stop("safety: ft_sample_stale", 0.08), false,
   "replies on a foreign id are not the sensor's: reply timeouts"},
  {"can_busoff",   "can_busoff",              stop("safety: can_bus_off", 0.02), false,
   "the firmware's controller off the bus"},
  // F/T sensor gauges (SCHUNK node)
  {"ft_saturate",  "ft_saturate",             stop("safety: ft_sensor_fault", 0.02), false,
   "a gauge at its rail: saturated samples are not used"},
  {"ft_stuck",     "ft_stuck",                stop("safety: ft_sensor_fault", 0.25), false,
   "stuck for firmware.stuck_gauge_cycles (20) replies while the others move"},
  {"ft_drift",     "ft_drift:n_per_s=5,axis=1", kRide, false,
   "not detectable from the sensor alone: the MEASURED force is held (see BiasDriftShiftsTheTrueForceByTheDrift)"},
  // camera (renderer, grabber)
  {"cam_drop",     "cam_drop:0.2",            kRide, false, "20 % of the frames lost: stale results are skipped, never for 2 s"},
  {"cam_occlude",  "cam_occlude:0.5",         kRide, false, "the top half covered: the scan lines across the centre still find the contour"},
  {"cam_black",    "cam_black",               stop("safety: vision_stale", 2.5), true,
   "no contour: what vision measured ages; contour following holds, then stops after stop_age (2 s)"},
  {"cam_saturated","cam_saturated",           stop("safety: vision_stale", 2.5), true, "as cam_black"},
  {"cam_drop",     "cam_drop:1",              stop("safety: vision_stale", 2.5), true, "no frames at all: as cam_black"},
  // encoders (encoder model)
  {"enc_glitch",   "enc_glitch:rad=0.05",     stop("safety: joint_velocity", 0.02), false,
   "a 50 mrad jump within one cycle reads as 5 rad/s, beyond 1.25 × 1 rad/s"},
};
// clang-format on

// A CSV log of a run: the header's column names and the rows' fields.
struct Csv {
  std::vector<std::string> head;
  std::vector<std::vector<std::string>> rows;
  std::size_t column(const std::string& name) const {
    const auto it = std::find(head.begin(), head.end(), name);
    if (it == head.end()) throw std::runtime_error("no column " + name);
    return static_cast<std::size_t>(it - head.begin());
  }
};

Csv read_csv(const std::string& path) {
  Csv c;
  const std::vector<std::string> lines = lines_of(read_file(path));
  for (std::size_t i = 0; i < lines.size(); ++i) {
    std::vector<std::string> f;
    std::istringstream in(lines[i]);
    for (std::string x; std::getline(in, x, ',');) f.push_back(x);
    if (i == 0) {
      c.head = f;
    } else {
      c.rows.push_back(f);
    }
  }
  return c;
}

struct FaultRun {
  emu::RunOutcome out;
  double first_stop_s = -1.0;  // first control step in phase `stopped`
  double path_at_fault_mm = 0.0, path_at_stop_mm = 0.0, path_late_mm = 0.0;  // late: 0.3 s after the fault
  std::uint64_t injected = 0;
};

FaultRun run_fault(const std::string& fault, const std::string& kind, const std::vector<std::string>& extra_sets = {}) {
  const std::string dir = temp_run_dir("fault_" + kind);
  RunRequest q;
  q.sets = emu::fault_overrides(fault);
  q.sets.insert(q.sets.end(), extra_sets.begin(), extra_sets.end());
  FaultRun r;
  r.out = run_scenario_into("sine_feedforward", dir, q);
  const Csv log = read_csv(dir + "/control.csv");
  const std::size_t path_col = log.column("path_mm");
  for (const std::vector<std::string>& f : log.rows) {
    const double t = std::stod(f.at(0));
    const double path = std::stod(f.at(path_col));
    if (t <= kFaultAt) r.path_at_fault_mm = path;
    if (t <= kFaultAt + 0.3) r.path_late_mm = path;
    if (f.at(1) == "stopped") {
      r.first_stop_s = t;
      r.path_at_stop_mm = path;
      break;
    }
  }
  const auto& f = r.out.summary["faults"];
  if (f.contains(kind)) r.injected = f[kind]["injected"].get<std::uint64_t>();
  std::filesystem::remove_all(dir);
  return r;
}

std::string describe(const FaultRun& r) {
  std::ostringstream o;
  o << r.out.outcome << " (" << r.out.reason << ")";
  if (r.first_stop_s >= 0.0) o << ", stopped " << (r.first_stop_s - kFaultAt) << " s after the fault";
  return o.str();
}

void PrintTo(const Expectation& e, std::ostream* os) { *os << e.fault; }

class FaultKinds : public ::testing::TestWithParam<Expectation> {};

TEST_P(FaultKinds, ExpectedOutcome) {
  const Expectation& e = GetParam();
  const Outcome& x = e.outcome;
  const std::string fault = std::string(e.fault) + kAt;
  SCOPED_TRACE(fault + ": " + e.why);
  const FaultRun r = run_fault(fault, e.kind, {kShort});
  ASSERT_GT(r.injected, 0u) << "the fault was not injected: " << describe(r);
  EXPECT_EQ(r.out.summary["log"]["records_dropped"].get<int>(), 0);

  switch (x.expect) {
    case Expect::ride_through:
      EXPECT_EQ(r.out.outcome, "completed") << describe(r);
      EXPECT_NEAR(r.out.summary["distance_mm"].get<double>(), 50.0, 2.0);
      EXPECT_LT(r.first_stop_s, 0.0) << describe(r);
      break;
    case Expect::safe_stop:
      EXPECT_EQ(r.out.outcome, "safe_stop") << describe(r);
      EXPECT_NE(r.out.reason.find(x.reason), std::string::npos) << describe(r);
      ASSERT_GE(r.first_stop_s, kFaultAt) << describe(r);
      EXPECT_LE(r.first_stop_s - kFaultAt, x.max_stop_s + 1e-9) << describe(r);
      if (e.slows_down && r.first_stop_s > kFaultAt + 0.3) {
        // From the vision age limit on, at most the slow-down scale (0.25) of 25 mm/s.
        const double v = (r.path_at_stop_mm - r.path_late_mm) / (r.first_stop_s - kFaultAt - 0.3);
        EXPECT_LE(v, 0.3 * 25.0) << "did not slow down: " << v << " mm/s";
      }
      break;
  }
}

std::string row_name(const ::testing::TestParamInfo<Expectation>& info) {
  std::string n = info.param.fault;
  (void)info.index;
  for (char& c : n) {
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  }
  return n;
}

INSTANTIATE_TEST_SUITE_P(Table, FaultKinds, ::testing::ValuesIn(kExpectations), row_name);

TEST(Faults, FivePercentCanDropCompletesSineFeedforward) {
  // The acceptance run: the whole scenario (550 mm) with 5 % of the frames lost.
  const FaultRun r = run_fault("can_drop:0.05", "can_drop");
  ASSERT_EQ(r.out.outcome, "completed") << describe(r);
  EXPECT_GT(r.out.summary["distance_mm"].get<double>(), 545.0);
  EXPECT_GT(r.injected, 100u);
  // The frames lost show as sensor faults; the force is still held.
  EXPECT_GT(r.out.summary["can"]["sensor_faults"].get<int>(), 0);
  EXPECT_NEAR(r.out.summary["force"]["mean_N"].get<double>(), 30.0, 3.0);
}

// Two runs in one process are not independent: the skills keep their state in static storage
// (firmware/skills/hooks.cpp) and a second run continues the first one's contour log. Tests
// that compare runs therefore run the CLI in child processes.
struct CliRun {
  nlohmann::ordered_json summary;
  std::string dir;
  int exit_code = -1;
};

CliRun run_cli(const std::string& tag, const std::vector<std::string>& args) {
  CliRun r;
  r.dir = temp_run_dir(tag);
  std::vector<std::string> argv = {VISFORCE_EMU_BINARY, "run", scenario_path("sine_feedforward"), "--out", r.dir, "--no-plots",
                                   "--quiet", "--set", kShort};
  argv.insert(argv.end(), args.begin(), args.end());
  Child c = spawn(argv);
  r.exit_code = c.wait(120.0);
  r.summary = nlohmann::ordered_json::parse(read_file(r.dir + "/summary.json"));
  return r;
}

// Mean of a column of a run's CSV over t0 <= t_s < t1.
double mean_of(const std::string& csv, const std::string& column, double t0, double t1) {
  const Csv log = read_csv(csv);
  const std::size_t col = log.column(column);
  double sum = 0.0;
  int n = 0;
  for (const std::vector<std::string>& f : log.rows) {
    const double t = std::stod(f.at(0));
    if (t >= t0 && t < t1) {
      sum += std::stod(f.at(col));
      ++n;
    }
  }
  return n > 0 ? sum / n : std::nan("");
}

TEST(Faults, BiasDriftShiftsTheTrueForceByTheDrift) {
  // The firmware regulates the MEASURED force; a bias drifting by 5 N/s on the sensor's y axis
  // (the contact normal here) moves the TRUE force by the drift, undetected (docs/safety.md).
  // Over 9.1-9.4 s the bias is 5 N/s × (9.25 − 7.8) s ≈ 7.3 N.
  const CliRun nominal = run_cli("drift_nominal", {});
  const CliRun drift = run_cli("drift", {"--fault", "ft_drift:n_per_s=5,axis=1@7.8"});
  ASSERT_EQ(nominal.summary["outcome"], "completed");
  ASSERT_EQ(drift.summary["outcome"], "completed") << drift.summary["reason"];
  EXPECT_GT(drift.summary["faults"]["ft_drift"]["injected"].get<int>(), 100);
  const double measured_nom = mean_of(nominal.dir + "/control.csv", "Fy", 9.1, 9.4);
  const double measured_drift = mean_of(drift.dir + "/control.csv", "Fy", 9.1, 9.4);
  EXPECT_NEAR(measured_drift, measured_nom, 1.5);  // the measurement is held at the set-point
  const double true_nom = mean_of(nominal.dir + "/world.csv", "Fn", 9.1, 9.4);
  const double true_drift = mean_of(drift.dir + "/world.csv", "Fn", 9.1, 9.4);
  EXPECT_NEAR(std::fabs(true_drift - true_nom), 5.0 * (9.25 - kFaultAt), 1.5) << true_nom << " → " << true_drift;
  std::filesystem::remove_all(nominal.dir);
  std::filesystem::remove_all(drift.dir);
}

TEST(Faults, SameSeedSameFaults) {
  const CliRun a = run_cli("seed_a", {"--fault", "can_drop:0.2@7.8"});
  const CliRun b = run_cli("seed_b", {"--fault", "can_drop:0.2@7.8"});
  const CliRun c = run_cli("seed_c", {"--fault", "can_drop:0.2@7.8", "--seed", "7"});
  EXPECT_EQ(emu::deterministic_summary(a.summary), emu::deterministic_summary(b.summary));
  EXPECT_GT(a.summary["faults"]["can_drop"]["injected"].get<int>(), 0);
  EXPECT_NE(a.summary["faults"]["can_drop"]["injected"], c.summary["faults"]["can_drop"]["injected"]);
  for (const auto* r : {&a, &b, &c}) std::filesystem::remove_all(r->dir);
}

TEST(Faults, WindowEndsTheFault) {
  // A bus-off with an end restarts the controller; frames dropped only inside the window.
  const FaultRun r = run_fault("can_drop:rate=1@7.8-7.82", "can_drop", {kShort});
  ASSERT_EQ(r.out.outcome, "completed") << describe(r);
  EXPECT_GE(r.injected, 2u);
  EXPECT_LE(r.injected, 6u);  // ~3 frames per 10 ms cycle while the replies still come
}

TEST(Faults, OverloadTripsTheTimingMonitor) {
  // The translation is checked in test_fault_spec.cpp; the run needs the stage monitors'
  // timing.inject keys (stage names of rt::kControlBudget). 5 ms more in the hybrid controller
  // stage for 0.2 s: every cycle over its budget but within its 10 ms period (no slip, the F/T
  // samples stay fresh), so five consecutive overruns end in the degradation policy's safe stop
  // (docs/timing.md, docs/safety.md `timing_overrun`). (20 ms would slip cycles and trip
  // ft_sample_stale first.)
  const std::string dir = temp_run_dir("fault_overload");
  RunRequest q;
  q.sets = emu::fault_overrides("overload:control.hybrid_controller=5000@7.8-8");
  q.sets.push_back(kShort);
  emu::RunOutcome out;
  try {
    out = run_scenario_into("sine_feedforward", dir, q);
  } catch (const emu::ScenarioError& e) {
    std::filesystem::remove_all(dir);
    FAIL() << e.what();
  }
  std::filesystem::remove_all(dir);
  EXPECT_EQ(out.outcome, "safe_stop") << out.reason;
  EXPECT_NE(out.reason.find("timing_overrun"), std::string::npos) << out.reason;
  EXPECT_GE(out.summary["timing"]["control"]["overruns"].get<int>(), 5);
}

}  // namespace
}  // namespace visforce::test
