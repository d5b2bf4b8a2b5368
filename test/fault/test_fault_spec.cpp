// The fault syntax (--fault KIND[:ARGS][@FROM[-TO]]), its translation into scenario keys, and
// the loader's checks of [faults]: every mistake is a clear error naming the problem.

#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "faults/fault_spec.hpp"
#include "runner/scenario.hpp"
#include "runner_test_util.hpp"

namespace visforce::test {
namespace {

using emu::fault_overrides;
using emu::FaultError;
using V = std::vector<std::string>;

std::string error_of(const std::string& arg) {
  try {
    fault_overrides(arg);
  } catch (const FaultError& e) {
    return e.what();
  }
  return "";
}

TEST(FaultSyntax, MainParameterWindowAndPairs) {
  EXPECT_EQ(fault_overrides("can_drop:0.05"), (V{"faults.can_drop={}", "faults.can_drop.rate=0.05"}));
  EXPECT_EQ(fault_overrides("ft_stuck@3"), (V{"faults.ft_stuck={}", "faults.ft_stuck.from_s=3"}));
  EXPECT_EQ(fault_overrides("cam_black@4-6.5"), (V{"faults.cam_black={}", "faults.cam_black.from_s=4", "faults.cam_black.to_s=6.5"}));
  EXPECT_EQ(fault_overrides("can_burst:12,period_s=1@2"),
            (V{"faults.can_burst={}", "faults.can_burst.frames=12", "faults.can_burst.period_s=1", "faults.can_burst.from_s=2"}));
  EXPECT_EQ(fault_overrides("enc_glitch:joint=2,rad=-0.1"),
            (V{"faults.enc_glitch={}", "faults.enc_glitch.joint=2", "faults.enc_glitch.rad=-0.1"}));
}

TEST(FaultSyntax, OverloadBecomesTimingInjectKeys) {
  EXPECT_EQ(fault_overrides("overload:control.hybrid_controller=300@2-4"),
            (V{"timing.inject.control.hybrid_controller_us=300", "timing.inject.from_s=2", "timing.inject.to_s=4"}));
  EXPECT_EQ(fault_overrides("overload:control.hybrid_controller=300,vision.isef_scan=2000"),
            (V{"timing.inject.control.hybrid_controller_us=300", "timing.inject.vision.isef_scan_us=2000"}));
  EXPECT_NE(error_of("overload").find("PARTITION.STAGE=US"), std::string::npos);
  EXPECT_NE(error_of("overload:force=3").find("PARTITION.STAGE"), std::string::npos);
  EXPECT_NE(error_of("overload:motion.force=3").find("control or vision"), std::string::npos);
  EXPECT_NE(error_of("overload:control.outputs=-3").find("whole microseconds"), std::string::npos);
}

TEST(FaultSyntax, ErrorsNameTheProblem) {
  EXPECT_NE(error_of("can_dorp:0.1").find("unknown fault kind 'can_dorp'"), std::string::npos);
  EXPECT_NE(error_of("can_drop:1.5").find("outside [0, 1]"), std::string::npos);
  EXPECT_NE(error_of("can_drop:x").find("expected a number"), std::string::npos);
  EXPECT_NE(error_of("can_drop:speed=1").find("unknown parameter 'speed'"), std::string::npos);
  EXPECT_NE(error_of("cam_black:1").find("takes no parameters"), std::string::npos);
  EXPECT_NE(error_of("can_drop@").find("time window"), std::string::npos);
  EXPECT_NE(error_of("can_drop@5-2").find("before it starts"), std::string::npos);
  EXPECT_NE(error_of("can_drop:").find("without parameters"), std::string::npos);
  EXPECT_NE(error_of("ft_stuck:gauge=1.5").find("whole number"), std::string::npos);
  EXPECT_NE(error_of("can_drop:rate=0.1,rate=0.2").find("given twice"), std::string::npos);
  EXPECT_NE(error_of("can_drop:count=3,0.1").find("first parameter"), std::string::npos);
}

TEST(FaultSyntax, EveryKindIsDocumented) {
  const std::string guide = read_file(source_dir() + "/docs/user-guide.md");
  const std::string emulator = read_file(source_dir() + "/docs/emulator.md");
  for (const emu::FaultKindInfo& k : emu::fault_kinds()) {
    SCOPED_TRACE(k.kind);
    EXPECT_NE(guide.find(std::string("`") + k.kind + "`"), std::string::npos);
    EXPECT_NE(emulator.find(std::string("`") + k.kind + "`"), std::string::npos);
  }
}

emu::Scenario load_with(const V& sets) { return emu::load_scenario(scenario_path("sine_feedforward"), sets); }

std::string load_error(const V& sets) {
  try {
    load_with(sets);
  } catch (const emu::ScenarioError& e) {
    return e.what();
  }
  return "";
}

TEST(FaultScenarioKeys, SetAndFaultAreTheSame) {
  const emu::Scenario a = load_with(fault_overrides("can_delay:us=3000,rate=0.5@1-2"));
  const emu::Scenario b = load_with({"faults.can_delay.us=3000", "faults.can_delay.rate=0.5", "faults.can_delay.from_s=1",
                                     "faults.can_delay.to_s=2"});
  ASSERT_EQ(a.faults.faults.size(), 1u);
  ASSERT_EQ(b.faults.faults.size(), 1u);
  EXPECT_EQ(a.faults.faults[0].params, b.faults.faults[0].params);
  EXPECT_EQ(a.faults.faults[0].from_s, 1.0);
  EXPECT_EQ(b.faults.faults[0].to_s, 2.0);
  EXPECT_EQ(a.faults.faults[0].param("us"), 3000.0);
  const emu::Scenario none = load_with({});
  EXPECT_TRUE(none.faults.empty());
}

TEST(FaultScenarioKeys, LoaderErrorsNameTheKey) {
  EXPECT_NE(load_error({"faults.can_drop=3"}).find("faults.can_drop: expected a table"), std::string::npos);
  EXPECT_NE(load_error({"faults.can_drop.rate=\"high\""}).find("faults.can_drop.rate: expected a number"), std::string::npos);
  EXPECT_NE(load_error({"faults.bogus.rate=1"}).find("unknown fault kind 'bogus'"), std::string::npos);
  EXPECT_NE(load_error({"faults.can_drop.rate=2"}).find("outside"), std::string::npos);
  EXPECT_NE(load_error({"faults.can_drop.from_s=-1"}).find(">= 0"), std::string::npos);
}

TEST(ScenarioLoaderFuzzFindings, ValuesThatWouldOverflowOrHangAreErrors) {
  // Found by fuzz_scenario: a window of 1e300 pixels was converted to int (UB).
  EXPECT_NE(load_error({"plant.camera.window=[1e300, 64]"}).find("plant.camera.window: must be in [8, 640]"), std::string::npos);
  EXPECT_NE(load_error({"plant.camera.window=[64.5, 64]"}).find("whole pixels"), std::string::npos);
  EXPECT_NE(load_error({"scenario.duration_s=inf"}).find("scenario.duration_s: must be in"), std::string::npos);
  EXPECT_NE(load_error({"scenario.duration_s=nan"}).find("scenario.duration_s"), std::string::npos);
  EXPECT_NE(load_error({"runner.can_bitrate=1e12"}).find("runner.can_bitrate"), std::string::npos);
  EXPECT_NE(load_error({"firmware.tare_samples=70000"}).find("firmware.tare_samples"), std::string::npos);
  EXPECT_NE(load_error({"firmware.tare_samples=9999999999"}).find("integer out of range"), std::string::npos);
  EXPECT_NE(load_error({"scenario.seed=-3"}).find("scenario.seed: must be >= 0"), std::string::npos);
  EXPECT_EQ(load_with({"scenario.seed=12345678901"}).runner.seed, 12345678901ull);
  EXPECT_EQ(load_error({"plant.camera.window=[64, 48]"}), "");
}

TEST(ScenarioLoaderRealTimeKeys, TheHostStallPauseAndTheCpu) {
  const emu::Scenario d = load_with({});
  EXPECT_EQ(d.runner.host_stall_pause_ms, 5.0);
  EXPECT_EQ(d.runner.realtime_cpu, -1);
  const emu::Scenario s = load_with({"runner.host_stall_pause_ms=0", "runner.realtime_cpu=0"});
  EXPECT_EQ(s.runner.host_stall_pause_ms, 0.0);
  EXPECT_EQ(s.runner.realtime_cpu, 0);
  EXPECT_NE(load_error({"runner.host_stall_pause_ms=-1"}).find("runner.host_stall_pause_ms: must be in"), std::string::npos);
  EXPECT_NE(load_error({"runner.realtime_cpu=-2"}).find("runner.realtime_cpu: must be in"), std::string::npos);
  EXPECT_NE(load_error({"runner.realtime_cpu=1.5"}).find("runner.realtime_cpu"), std::string::npos);
}

}  // namespace
}  // namespace visforce::test
