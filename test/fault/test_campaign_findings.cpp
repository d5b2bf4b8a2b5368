// What the fault campaigns found (docs/safety.md, "Fault campaign"), replayed exactly: the
// scenario, seed and faults of a violating run, checked with the campaign's own invariants
// (runner/run_invariants.hpp) and the outcome the fix gives.

#include <filesystem>
#include <ostream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "faults/fault_spec.hpp"
#include "runner/run_invariants.hpp"
#include "runner_test_util.hpp"

namespace visforce::test {
namespace {

struct Finding {
  const char* name;
  const char* scenario;
  std::uint64_t seed;
  double duration_s;
  std::vector<std::string> faults;
  const char* outcome;      // summary outcome
  const char* stop_reason;  // safety.reason ("" when completed)
  const char* what;         // what went wrong before the fix
};

void PrintTo(const Finding& f, std::ostream* os) { *os << f.name; }

emu::RunVerdict replay(const Finding& f) {
  const std::string dir = temp_run_dir(std::string("finding_") + f.name);
  RunRequest q;
  q.seed = f.seed;
  q.sets.push_back("scenario.duration_s=" + std::to_string(f.duration_s));
  std::vector<std::string> kinds;
  for (const std::string& fault : f.faults) {
    const std::vector<std::string> sets = emu::fault_overrides(fault);
    q.sets.insert(q.sets.end(), sets.begin(), sets.end());
    kinds.push_back(fault.substr(0, fault.find_first_of(":@")));
  }
  const emu::Scenario s = emu::load_scenario(scenario_path(f.scenario), q.sets);
  run_scenario_into(f.scenario, dir, q);
  emu::InvariantLimits limits;
  limits.force_limit_n = s.firmware.force_limit_n;
  limits.drifts = emu::drifts_of(f.faults);
  emu::RunVerdict v = emu::check_run_invariants(dir, 0, kinds, limits);
  std::filesystem::remove_all(dir);
  return v;
}

class CampaignFinding : public ::testing::TestWithParam<Finding> {};

TEST_P(CampaignFinding, KeepsEveryInvariant) {
  const Finding& f = GetParam();
  SCOPED_TRACE(std::string(f.scenario) + ", seed " + std::to_string(f.seed) + ": " + f.what);
  const emu::RunVerdict v = replay(f);
  EXPECT_FALSE(v.crashed);
  EXPECT_TRUE(v.violations.empty()) << v.violations.front();
  EXPECT_EQ(v.outcome, f.outcome);
  EXPECT_EQ(v.stop_reason, f.stop_reason);
}

const Finding kFindings[] = {
    {"occluder_in_contact", "guarded_approach", 363378, 30.0, {"cam_occlude:fraction=0.814093,level=221@5.276"},
     "completed", "",
     "an occluder while the probe pressed on the block read as free space: the capped 60 mm/s vision part drove it "
     "into the block (sensor_overload, 224 N held after the stop)"},
    {"untimed_wait_behind_occluder", "traded_eol", 10886, 90.0,
     {"cam_black@11.785", "cam_occlude:fraction=0.347426,level=13@15.120"}, "safe_stop", "vision_stale",
     "SUBTASK 1.8 (no timeout) waited for a contour the covered camera could not see until the time limit"},
    {"drift_jams_the_door_tool", "door_polishing", 81816, 80.0,
     {"ft_drift:n_per_s=0.918519,axis=0@3.040", "enc_glitch:rad=-5.99667,joint=2,duration_s=0.706062@21.038-22.215"},
     "safe_stop", "contact_force",
     "the filtered force reached the limit 90 ms late: 206 N true force held after the stop"},
    {"drift_and_rare_frames_in_a_corner", "corner_vision", 154667, 60.0,
     {"ft_drift:n_per_s=-1.02104,axis=0@0.032", "cam_drop:rate=0.815506@4.211"}, "safe_stop", "contact_force",
     "the filtered force lagged a 50 mm/s push into the corner: sensor_overload, 265 N true force"},
};

std::string finding_name(const ::testing::TestParamInfo<Finding>& info) { return info.param.name; }

INSTANTIATE_TEST_SUITE_P(Replayed, CampaignFinding, ::testing::ValuesIn(kFindings), finding_name);

}  // namespace
}  // namespace visforce::test
