// Stage statistics, partition monitors and the degradation policy on scripted timing sequences.
// Expected values are computed independently (closed forms of the scripted sequences, or a
// two-pass computation in long double over the same samples).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <vector>

#include "no_allocation.hpp"
#include "rt/stage_monitor.hpp"

namespace visforce::rt {
namespace {

// ---- StageStats ----

TEST(StageStats, EmptyStatisticsAreZero) {
  const StageStats s;
  EXPECT_EQ(s.count(), 0u);
  EXPECT_EQ(s.min_us(), 0u);
  EXPECT_EQ(s.max_us(), 0u);
  EXPECT_EQ(s.mean_us(), 0.0);
  EXPECT_EQ(s.rms_us(), 0.0);
  EXPECT_EQ(s.stddev_us(), 0.0);
  EXPECT_EQ(s.overruns(), 0u);
}

TEST(StageStats, MatchesATwoPassComputationOnAScriptedSequence) {
  const std::vector<TimeUs> d = {120, 95, 400, 101, 99, 250, 100, 0, 3000, 180};
  StageStats s;
  std::uint64_t over = 0;
  for (TimeUs x : d) {
    const bool o = s.add(x, 200);
    EXPECT_EQ(o, x > 200) << x;
    over += x > 200;
  }
  long double sum = 0, sum_sq = 0;
  for (TimeUs x : d) {
    sum += x;
    sum_sq += static_cast<long double>(x) * x;
  }
  const long double n = static_cast<long double>(d.size());
  const long double mean = sum / n;
  long double dev = 0;
  for (TimeUs x : d) dev += (x - mean) * (x - mean);
  EXPECT_EQ(s.count(), d.size());
  EXPECT_EQ(s.overruns(), over);
  EXPECT_EQ(s.overruns(), 3u);  // 400, 250, 3000
  EXPECT_EQ(s.min_us(), 0u);
  EXPECT_EQ(s.max_us(), 3000u);
  EXPECT_EQ(s.last_us(), 180u);
  EXPECT_EQ(s.total_us(), 4345u);
  EXPECT_DOUBLE_EQ(s.mean_us(), static_cast<double>(mean));
  EXPECT_NEAR(s.stddev_us(), static_cast<double>(std::sqrt(dev / n)), 1e-9);
  EXPECT_NEAR(s.rms_us(), static_cast<double>(std::sqrt(sum_sq / n)), 1e-9);
}

TEST(StageStats, ABudgetIsAnUpperBoundThatMayBeReached) {
  StageStats s;
  EXPECT_FALSE(s.add(200, 200));
  EXPECT_TRUE(s.add(201, 200));
  EXPECT_EQ(s.overruns(), 1u);
}

TEST(StageStats, NegativeAndHugeDurationsAreClamped) {
  StageStats s;
  s.add(-5, 10);
  EXPECT_EQ(s.last_us(), 0u);
  s.add(TimeUs{1} << 40, 10);  // 12.7 days in µs
  EXPECT_EQ(s.last_us(), kMaxDurationUs);
  EXPECT_EQ(s.max_us(), kMaxDurationUs);
  EXPECT_EQ(s.total_us(), std::uint64_t{kMaxDurationUs});
}

// A day at 100 Hz: 8.64 million cycles of 1000 or 1002 µs alternately (mean 1001, σ = 1).
// The naive Σx² − n·mean² loses σ here to cancellation (≈ 8.7·10¹² against a difference of
// 8.6·10⁶ in double: the result would be off by several percent); Welford keeps it to 1e-6.
TEST(StageStats, StaysAccurateOverADayOfControlCycles) {
  StageStats s;
  constexpr std::uint64_t kDay = 8'640'000;
  for (std::uint64_t i = 0; i < kDay; ++i) s.add(i % 2 ? 1002 : 1000, 2000);
  EXPECT_EQ(s.count(), kDay);
  EXPECT_EQ(s.total_us(), kDay * 1001);
  EXPECT_DOUBLE_EQ(s.mean_us(), 1001.0);
  EXPECT_NEAR(s.stddev_us(), 1.0, 1e-6);
  EXPECT_NEAR(s.rms_us(), std::sqrt(1001.0 * 1001.0 + 1.0), 1e-9);
  EXPECT_EQ(s.overruns(), 0u);
}

TEST(StageStats, SumsOfSaturatedDurationsDoNotWrap) {
  // 100 Hz for a year with every cycle using its whole 10 ms needs 48 bits; even durations at
  // the 32-bit ceiling take 2³² samples to fill the 64-bit sum. A 32-bit sum would wrap at the
  // second sample here.
  constexpr std::uint64_t kYearOfPeriodsUs = 100ull * 3600 * 24 * 366 * 10'000;
  static_assert(kYearOfPeriodsUs < (std::uint64_t{1} << 48));
  StageStats s;
  for (int i = 0; i < 1000; ++i) s.add(TimeUs{kMaxDurationUs}, 10);
  EXPECT_EQ(s.total_us(), 1000ull * kMaxDurationUs);
  EXPECT_DOUBLE_EQ(s.mean_us(), static_cast<double>(kMaxDurationUs));
  EXPECT_NEAR(s.stddev_us(), 0.0, 1e-6);
  EXPECT_EQ(s.overruns(), 1000u);
}

TEST(StageStats, UpdatesDoNotAllocate) {
  StageStats s;
  EXPECT_NO_ALLOCATION(for (int i = 0; i < 100; ++i) s.add(i, 50));
  EXPECT_EQ(s.overruns(), 49u);
}

// ---- budget tables ----

TEST(PartitionBudget, TablesAreConsistentAndNamedInOrder) {
  EXPECT_TRUE(kControlBudget.consistent());
  EXPECT_TRUE(kVisionBudget.consistent());
  EXPECT_EQ(kControlBudget.period_us, 10'000u);
  EXPECT_EQ(kVisionBudget.period_us, 40'000u);
  for (std::size_t i = 0; i < kControlBudget.kStages; ++i) {
    EXPECT_STREQ(kControlBudget.stages[i].name, to_string(static_cast<ControlStage>(i)));
  }
  for (std::size_t i = 0; i < kVisionBudget.kStages; ++i) {
    EXPECT_STREQ(kVisionBudget.stages[i].name, to_string(static_cast<VisionStage>(i)));
  }
  // Issue 9's stage lists, and the book's C40 (10-15 ms per image) far above our vision budget.
  EXPECT_EQ(kControlBudget.kStages, 6u);
  EXPECT_EQ(kVisionBudget.kStages, 8u);
  EXPECT_LE(kVisionBudget.cycle_budget_us, 10'000u);
}

TEST(PartitionBudget, InconsistentTablesAreRecognised) {
  enum class Two : std::uint8_t { a, b, count };
  constexpr PartitionBudget<Two> over{"x", 1000, 100, {{"a", 60, false}, {"b", 60, false}}};
  constexpr PartitionBudget<Two> long_cycle{"x", 1000, 2000, {{"a", 60, false}, {"b", 60, false}}};
  constexpr PartitionBudget<Two> zero{"x", 1000, 200, {{"a", 0, false}, {"b", 60, false}}};
  constexpr PartitionBudget<Two> ok{"x", 1000, 120, {{"a", 60, false}, {"b", 60, true}}};
  static_assert(!over.consistent());
  static_assert(!long_cycle.consistent());
  static_assert(!zero.consistent());
  static_assert(ok.consistent());
  EXPECT_EQ(ok.stage_sum_us(), 120u);
}

// ---- PartitionMonitor ----

// Runs one control cycle released at `t` whose stages take the given times (µs).
CycleReport run_cycle(ControlMonitor& m, TimeUs t, const std::vector<TimeUs>& stage_us) {
  EXPECT_TRUE(m.release(t));
  m.begin_cycle(t);
  TimeUs now = t;
  for (std::size_t i = 0; i < stage_us.size(); ++i) {
    now += stage_us[i];
    m.end_stage(static_cast<ControlStage>(i), now);
  }
  return m.end_cycle(now);
}

const std::vector<TimeUs> kNominal = {30, 10, 10, 5, 60, 5};  // 120 µs in all

TEST(PartitionMonitor, StagesAndCyclesAreMeasuredFromMarks) {
  ControlMonitor m(kControlBudget);
  const CycleReport r = run_cycle(m, 0, kNominal);
  EXPECT_EQ(r.cycle, 1u);
  EXPECT_EQ(r.duration_us, 120u);
  EXPECT_EQ(r.response_us, 120u);
  EXPECT_FALSE(r.overrun);
  EXPECT_FALSE(r.deadline_missed);
  EXPECT_EQ(r.stage_overruns, 0u);
  EXPECT_EQ(m.stage(ControlStage::outputs).last_us(), 60u);
  EXPECT_EQ(m.stage(ControlStage::force_acquisition).last_us(), 30u);
  EXPECT_EQ(m.cycle().last_us(), 120u);
  EXPECT_EQ(m.cycles(), 1u);
  EXPECT_FALSE(m.running());
}

TEST(PartitionMonitor, AStageOverItsBudgetIsFlaggedAndNamed) {
  ControlMonitor m(kControlBudget);
  std::vector<TimeUs> t = kNominal;
  t[static_cast<std::size_t>(ControlStage::kinematics)] = 90;  // budget 40
  const CycleReport r = run_cycle(m, 0, t);
  EXPECT_EQ(r.stage_overruns, 1u << static_cast<int>(ControlStage::kinematics));
  EXPECT_EQ(r.worst_stage, static_cast<std::uint8_t>(ControlStage::kinematics));
  EXPECT_FALSE(r.overrun);  // 200 µs: the cycle as a whole is still inside its 600 µs
  EXPECT_EQ(m.stage(ControlStage::kinematics).overruns(), 1u);
  EXPECT_EQ(m.stage_overruns(), 1u);
}

TEST(PartitionMonitor, ACycleOverItsBudgetIsAnOverrunAndLateOneADeadlineMiss) {
  ControlMonitor m(kControlBudget);
  std::vector<TimeUs> t = kNominal;
  t[static_cast<std::size_t>(ControlStage::outputs)] = 700;  // cycle 760 > 600
  CycleReport r = run_cycle(m, 0, t);
  EXPECT_TRUE(r.overrun);
  EXPECT_FALSE(r.deadline_missed);
  EXPECT_EQ(m.cycle().overruns(), 1u);
  // Started 9.5 ms after its release and ran 760 µs: done after 10.26 ms > one period.
  EXPECT_TRUE(m.release(10'000));
  m.begin_cycle(19'500);
  r = m.end_cycle(20'260);
  EXPECT_EQ(r.response_us, 10'260u);
  EXPECT_TRUE(r.deadline_missed);
  EXPECT_EQ(m.deadline_misses(), 1u);
}

TEST(PartitionMonitor, AReleaseWhileACycleRunsIsASlip) {
  ControlMonitor m(kControlBudget);
  ASSERT_TRUE(m.release(0));
  m.begin_cycle(0);
  EXPECT_FALSE(m.release(10'000));  // the board's tick arrives in the middle of the cycle
  EXPECT_FALSE(m.release(20'000));
  const CycleReport r = m.end_cycle(25'000);
  EXPECT_EQ(m.slips(), 2u);
  EXPECT_TRUE(r.overrun);
  EXPECT_TRUE(r.deadline_missed);
  EXPECT_TRUE(m.release(30'000));
}

TEST(PartitionMonitor, ALockstepReleaseBeforeThePreviousEndIsASlip) {
  // Lockstep: a cycle is simulated in one go, so the next release is only judged against the
  // end time of the previous cycle (here 10.5 ms, after an injected 10.38 ms of outputs).
  ControlMonitor m(kControlBudget);
  std::vector<TimeUs> t = kNominal;
  t[static_cast<std::size_t>(ControlStage::outputs)] = 10'440;
  const CycleReport r = run_cycle(m, 0, t);
  EXPECT_EQ(r.duration_us, 10'500u);
  EXPECT_FALSE(m.release(10'000));
  EXPECT_EQ(m.slips(), 1u);
  EXPECT_TRUE(m.release(20'000));
  EXPECT_EQ(m.slips(), 1u);
}

TEST(PartitionMonitor, StatisticsAccumulateOverCyclesWithoutAllocation) {
  ControlMonitor m(kControlBudget);
  TimeUs t = 0;
  EXPECT_NO_ALLOCATION(for (int k = 0; k < 100; ++k, t += 10'000) {
    m.release(t);
    m.begin_cycle(t);
    m.end_stage(ControlStage::force_acquisition, t + 20 + k % 3);  // 20, 21, 22
    m.mark(t + 30);
    m.record_stage(ControlStage::outputs, 50);
    m.end_cycle(t + 100);
  });
  const StageStats& f = m.stage(ControlStage::force_acquisition);
  EXPECT_EQ(f.count(), 100u);
  EXPECT_EQ(f.min_us(), 20u);
  EXPECT_EQ(f.max_us(), 22u);
  EXPECT_NEAR(f.mean_us(), (34 * 20 + 33 * 21 + 33 * 22) / 100.0, 1e-12);
  EXPECT_EQ(m.stage(ControlStage::kinematics).count(), 0u);
  EXPECT_EQ(m.cycle().count(), 100u);
  EXPECT_EQ(m.cycle().max_us(), 100u);
  m.reset();
  EXPECT_EQ(m.cycles(), 0u);
  EXPECT_EQ(m.stage(ControlStage::force_acquisition).count(), 0u);
}

TEST(PartitionMonitor, VisionPartitionUsesItsOwnTable) {
  VisionMonitor m(kVisionBudget);
  m.release(0);
  m.begin_cycle(0);
  m.end_stage(VisionStage::grab, 100);
  m.end_stage(VisionStage::isef_scan, 1'200);  // 1100 > 1000
  const CycleReport r = m.end_cycle(1'300);
  EXPECT_EQ(r.stage_overruns, 1u << static_cast<int>(VisionStage::isef_scan));
  EXPECT_FALSE(r.overrun);
  EXPECT_STREQ(m.budget()[VisionStage::feedforward].name, "feedforward");
  EXPECT_TRUE(m.budget()[VisionStage::feedforward].optional);
}

// ---- DegradationPolicy ----

// Feeds a script of overrun flags ('x' overrun, '.' on time) and returns the level after each.
std::string levels(DegradationPolicy& p, const char* script) {
  std::string out;
  std::uint64_t cycle = 0;
  for (const char* c = script; *c; ++c) {
    const DegradationEvent e = p.update(*c == 'x', ++cycle);
    out += e.level == DegradationLevel::nominal ? 'N' : e.level == DegradationLevel::degraded ? 'D' : 'S';
  }
  return out;
}

TEST(DegradationPolicy, ScriptedSequenceGivesTheDocumentedLevels) {
  DegradationPolicy p;
  // isolated overruns never degrade; the 2nd of a pair does; the 5th in a row stops (latched).
  EXPECT_EQ(levels(p, ".x.x.xx..xxxxx..."), "NNNNNNDDDDDDDSSSS");
  EXPECT_EQ(p.level(), DegradationLevel::safe_stop);
  EXPECT_EQ(p.reason(), TimingReason::consecutive_overruns);
  EXPECT_EQ(p.changed_at(), 14u);
  EXPECT_EQ(p.speed_scale(), 0.0);
  EXPECT_FALSE(p.run_optional());
}

TEST(DegradationPolicy, EventsNameTheChange) {
  DegradationPolicy p;
  EXPECT_FALSE(p.update(true, 1).changed);
  const DegradationEvent d = p.update(true, 2);
  EXPECT_TRUE(d.changed);
  EXPECT_EQ(d.previous, DegradationLevel::nominal);
  EXPECT_EQ(d.level, DegradationLevel::degraded);
  EXPECT_EQ(d.reason, TimingReason::consecutive_overruns);
  EXPECT_EQ(d.consecutive_overruns, 2u);
  EXPECT_EQ(d.cycle, 2u);
  EXPECT_STREQ(to_string(d.level), "degraded");
  EXPECT_STREQ(to_string(d.reason), "consecutive_overruns");
  EXPECT_DOUBLE_EQ(p.speed_scale(), 0.5);
  EXPECT_FALSE(p.run_optional());
  p.update(true, 3);
  p.update(true, 4);
  const DegradationEvent s = p.update(true, 5);
  EXPECT_TRUE(s.changed);
  EXPECT_EQ(s.previous, DegradationLevel::degraded);
  EXPECT_EQ(s.level, DegradationLevel::safe_stop);
  EXPECT_STREQ(to_string(s.level), "safe_stop");
}

TEST(DegradationPolicy, DegradedRecoversAfterEnoughOnTimeCycles) {
  DegradationConfig c;
  c.recover_after = 3;
  DegradationPolicy p(c);
  EXPECT_EQ(levels(p, "xx..x...."), "NDDDDDDNN");
  EXPECT_EQ(p.reason(), TimingReason::recovered);
  EXPECT_TRUE(p.run_optional());
  EXPECT_EQ(p.speed_scale(), 1.0);
}

TEST(DegradationPolicy, SafeStopIsLatchedUntilReset) {
  DegradationPolicy p;
  levels(p, "xxxxx");
  EXPECT_EQ(levels(p, std::string(300, '.').c_str()), std::string(300, 'S'));
  p.reset();
  EXPECT_EQ(p.level(), DegradationLevel::nominal);
  EXPECT_EQ(p.reason(), TimingReason::none);
  EXPECT_EQ(p.consecutive_overruns(), 0u);
  EXPECT_EQ(levels(p, ".x"), "NN");
}

TEST(DegradationPolicy, ThresholdsAreConfigurable) {
  DegradationConfig c;
  c.degrade_after = 3;
  c.stop_after = 4;
  DegradationPolicy p(c);
  EXPECT_EQ(levels(p, "xx.xxxx"), "NNNNNDS");
  DegradationConfig never;
  never.degrade_after = 0;
  never.stop_after = 0;
  DegradationPolicy q(never);
  EXPECT_EQ(levels(q, "xxxxxxxxxx"), "NNNNNNNNNN");
  DegradationConfig stop_only;
  stop_only.degrade_after = 0;
  DegradationPolicy r(stop_only);
  EXPECT_EQ(levels(r, "xxxxx"), "NNNNS");
}

TEST(DegradationPolicy, ConfigValidity) {
  EXPECT_TRUE(DegradationConfig{}.valid());
  DegradationConfig c;
  c.degrade_after = 5;
  c.stop_after = 5;
  EXPECT_FALSE(c.valid());
  c.stop_after = 0;
  EXPECT_TRUE(c.valid());
  c.degraded_speed_scale = 0.0;
  EXPECT_FALSE(c.valid());
  c.degraded_speed_scale = std::nan("");
  EXPECT_FALSE(c.valid());
}

TEST(DegradationPolicy, MonitorAndPolicyTogetherOnInjectedStageTimes) {
  // The lockstep use: an injected extra time in the outputs stage from cycle 10 on.
  ControlMonitor m(kControlBudget);
  DegradationPolicy p;
  std::vector<DegradationLevel> seen;
  std::uint64_t stop_cycle = 0;
  for (int k = 0; k < 20; ++k) {
    std::vector<TimeUs> t = kNominal;
    if (k >= 10) t[static_cast<std::size_t>(ControlStage::outputs)] += 800;  // injected
    const CycleReport r = run_cycle(m, k * 10'000, t);
    const DegradationEvent e = p.update(r.overrun, r.cycle);
    if (e.changed) seen.push_back(e.level);
    if (e.changed && e.level == DegradationLevel::safe_stop) stop_cycle = e.cycle;
  }
  ASSERT_EQ(seen.size(), 2u);
  EXPECT_EQ(seen[0], DegradationLevel::degraded);
  EXPECT_EQ(seen[1], DegradationLevel::safe_stop);
  EXPECT_EQ(stop_cycle, 15u);  // cycles 11..15 (1-based) overran
  EXPECT_EQ(m.cycle().overruns(), 10u);
  EXPECT_EQ(m.stage(ControlStage::outputs).overruns(), 10u);
}

TEST(StageNames, EveryEnumeratorHasAName) {
  for (int i = 0; i < static_cast<int>(ControlStage::count); ++i) {
    EXPECT_STRNE(to_string(static_cast<ControlStage>(i)), "unknown_control_stage");
  }
  for (int i = 0; i < static_cast<int>(VisionStage::count); ++i) {
    EXPECT_STRNE(to_string(static_cast<VisionStage>(i)), "unknown_vision_stage");
  }
  EXPECT_STREQ(to_string(DegradationLevel::nominal), "nominal");
  EXPECT_STREQ(to_string(TimingReason::recovered), "recovered");
}

}  // namespace
}  // namespace visforce::rt
