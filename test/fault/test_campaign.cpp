// The fault campaign's parts (docs/safety.md, "Fault campaign"): the random schedules (within
// the ranges, distinct kinds, each a valid --fault, the same for the same seed), the oracle of
// consequences (every kind the injector knows has one), and the invariant checks on outputs
// made to break each invariant.

#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>

#include <gtest/gtest.h>

#include "faults/fault_consequences.hpp"
#include "faults/fault_spec.hpp"
#include "runner/fault_schedule.hpp"
#include "runner/process_pool.hpp"
#include "runner/run_invariants.hpp"
#include "runner_test_util.hpp"

namespace visforce::test {
namespace {

using namespace visforce::emu;

TEST(FaultSchedule, DistinctKindsWithinTheRangesEachAValidFault) {
  Xoshiro256 rng(42);
  std::set<std::string> kinds_seen;
  for (int n = 0; n < 500; ++n) {
    const int count = 1 + n % 3;
    const auto sched = random_fault_schedule(rng, count, 20.0);
    ASSERT_EQ(static_cast<int>(sched.size()), count);
    std::set<std::string> kinds;
    for (const ScheduledFault& f : sched) {
      EXPECT_TRUE(kinds.insert(f.kind).second) << "twice: " << f.kind;
      kinds_seen.insert(f.kind);
      EXPECT_GE(f.from_s, 0.0);
      EXPECT_LE(f.from_s, 20.0);
      if (f.to_s >= 0.0) {
        EXPECT_GE(f.to_s - f.from_s, 0.0099);
        EXPECT_LE(f.to_s - f.from_s, 3.0001);
      }
      // The argument parses (ranges, names, window) as the run will parse it.
      EXPECT_NO_THROW(fault_overrides(f.arg)) << f.arg;
      EXPECT_FALSE(stop_reasons_for(f.kind).empty()) << f.kind;
    }
  }
  // Every kind the injector knows is drawn, and the stage overload.
  for (const FaultKindInfo& k : fault_kinds()) EXPECT_TRUE(kinds_seen.count(k.kind)) << k.kind;
  EXPECT_TRUE(kinds_seen.count("overload"));
}

TEST(FaultSchedule, TheSameSeedGivesTheSameSchedule) {
  Xoshiro256 a(7), b(7);
  for (int n = 0; n < 20; ++n) {
    const auto x = random_fault_schedule(a, 3, 10.0), y = random_fault_schedule(b, 3, 10.0);
    for (std::size_t i = 0; i < x.size(); ++i) EXPECT_EQ(x[i].arg, y[i].arg);
  }
}

TEST(FaultSchedule, TheCampaignRangesCapTheUnboundedParameters) {
  EXPECT_EQ(campaign_range("can_burst", "frames").hi, 100.0);
  EXPECT_TRUE(campaign_range("can_burst", "frames").integer);
  EXPECT_EQ(campaign_range("can_delay", "us").hi, 20'000.0);
  EXPECT_EQ(campaign_range("ft_drift", "n_per_s").lo, -2.0);
  EXPECT_EQ(campaign_range("can_drop", "rate").hi, 1.0);  // documented range as it is
  EXPECT_FALSE(campaign_range("can_drop", "rate").integer);
}

// A run folder written by hand: the files a run leaves, with one thing wrong at a time.
struct FakeRun {
  std::string dir = temp_run_dir("fake_run");
  std::string outcome = "safe_stop", stop_reason = "ft_sample_stale", safety_reason = "ft_sample_stale";
  std::string stopped_row_drive = "6", stopped_row_vx = "0.0000", world_fx = "30.000";
  int control_records = 3, can_frames = 2;
  void write() const {
    std::filesystem::create_directories(dir);
    std::ofstream(dir + "/summary.json") << R"({"outcome":")" << outcome << R"(","reason":"safety: )" << safety_reason
                                         << R"(","stop_reason":")" << stop_reason << R"(","safety":{"reason":")"
                                         << safety_reason << R"("},"log":{"records_dropped":0,"control_records":)"
                                         << control_records << R"(,"vision_records":1},"can":{"frames":)" << can_frames << "}}";
    std::ofstream c(dir + "/control.csv");
    c << "t_s,phase,vx_cmd,vy_cmd,vz_cmd,wx_cmd,wy_cmd,wz_cmd,drive_state\n";
    c << "0.0100,running,25.0,0,0,0,0,0,3\n";
    c << "0.0200,stopped," << stopped_row_vx << ",0,0,0,0,0," << stopped_row_drive << "\n";
    c << "0.0300,stopped,0,0,0,0,0,0,6\n";
    std::ofstream(dir + "/vision.csv") << "t_exp_s,status\n0.04,ok\n";
    std::ofstream(dir + "/path.csv") << "s_mm,x_mm\n";
    std::ofstream w(dir + "/world.csv");
    w << "t_s,Fx_abs,Fy_abs,Fz_abs,path_err_mm\n";
    for (int i = 0; i < 30; ++i) w << 0.01 * i << "," << world_fx << ",0,0,\n";
    std::ofstream(dir + "/can.log") << "(0.000047) vcan0 20F#\n(0.000276) vcan0 20F#030403F9\n";
  }
  RunVerdict check(const std::vector<std::string>& kinds = {"can_drop"}) const {
    write();
    return check_run_invariants(dir, 0, kinds, InvariantLimits{});
  }
  ~FakeRun() { std::filesystem::remove_all(dir); }
};

TEST(RunInvariants, AGoodRunKeepsThemAll) {
  const RunVerdict v = FakeRun{}.check();
  EXPECT_TRUE(v.violations.empty()) << v.violations.front();
  EXPECT_EQ(v.stop_reason, "ft_sample_stale");
}

TEST(RunInvariants, EachBrokenInvariantIsNamed) {
  auto first = [](const RunVerdict& v) { return v.violations.empty() ? std::string("none") : v.violations.front(); };
  {
    FakeRun r;  // a stop its fault does not explain
    EXPECT_NE(first(r.check({"cam_black"})).find("not a documented consequence of cam_black"), std::string::npos);
  }
  {
    FakeRun r;
    r.stopped_row_drive = "3";  // drives still enabled in the stop's cycle
    EXPECT_NE(first(r.check()).find("drives not tripped"), std::string::npos);
  }
  {
    FakeRun r;
    r.stopped_row_vx = "4.0";  // a twist still commanded
    EXPECT_NE(first(r.check()).find("twist commanded"), std::string::npos);
  }
  {
    FakeRun r;
    r.world_fx = "450.0";  // over the ceiling, and over the task limit for 0.29 s
    const RunVerdict v = r.check();
    ASSERT_EQ(v.violations.size(), 2u);
    EXPECT_NE(v.violations[0].find("above the task limit"), std::string::npos);
    EXPECT_NE(v.violations[1].find("over the ceiling"), std::string::npos);
  }
  {
    FakeRun r;
    r.world_fx = "nan";
    EXPECT_NE(first(r.check()).find("world.csv line 2, Fx_abs: nan"), std::string::npos);
  }
  {
    FakeRun r;
    r.control_records = 4;  // the summary counts a record the log does not hold
    EXPECT_NE(first(r.check()).find("control.csv has 3 records"), std::string::npos);
  }
  {
    FakeRun r;
    r.can_frames = 5;
    EXPECT_NE(first(r.check()).find("can.log has 2 frames"), std::string::npos);
  }
  {
    FakeRun r;
    r.outcome = "error";
    EXPECT_NE(first(r.check()).find("outcome 'error'"), std::string::npos);
  }
  {
    FakeRun r;
    r.stop_reason = "none";
    const RunVerdict v = r.check();
    EXPECT_TRUE(v.unnamed_stop);
  }
}

TEST(RunInvariants, TheStopMayAddItsOvershootAndADriftWhatTheSensorCouldNotShow) {
  // FakeRun stops at 0.02 s and holds world_fx from 0 to 0.29 s: over the 200 N limit only
  // 0.02 s before the stop, then held by the brakes.
  {
    FakeRun r;
    r.world_fx = "215.0";  // within the stop's 10 % (20 N)
    const RunVerdict v = r.check();
    EXPECT_TRUE(v.violations.empty()) << v.violations.front();
  }
  {
    FakeRun r;
    r.world_fx = "225.0";  // more than the stop can add
    const RunVerdict v = r.check();
    ASSERT_FALSE(v.violations.empty());
    EXPECT_NE(v.violations.front().find("drift and stop overshoot"), std::string::npos) << v.violations.front();
  }
  // A drift of 2 N/s from 0.1 s: the sensor shows 2·(t − 0.1) N less than the truth.
  const std::vector<ForceDrift> d = drifts_of({"ft_drift:n_per_s=-2,axis=1@0.1-5", "can_drop:0.1", "ft_drift:9,axis=4"});
  ASSERT_EQ(d.size(), 1u);  // the moment drift (axis 4) is no force
  EXPECT_DOUBLE_EQ(d[0].at(0.05), 0.0);
  EXPECT_DOUBLE_EQ(d[0].at(1.1), 2.0);
  EXPECT_DOUBLE_EQ(d[0].at(5.0), 0.0);  // the injector drops the bias at the window's end
  EXPECT_THROW(drifts_of({"ft_drift:n_per_s=x"}), FaultError);
}

TEST(RunInvariants, CrashesAndHangs) {
  FakeRun r;
  r.write();
  EXPECT_TRUE(check_run_invariants(r.dir, 134, {"can_drop"}, {}).crashed);  // SIGABRT
  const RunVerdict hang = check_run_invariants(r.dir, kTimedOut, {"can_drop"}, {});
  EXPECT_EQ(hang.outcome, "hang");
  EXPECT_TRUE(hang.crashed);
  std::filesystem::remove(r.dir + "/summary.json");
  EXPECT_TRUE(check_run_invariants(r.dir, 0, {"can_drop"}, {}).crashed);
}

}  // namespace
}  // namespace visforce::test
