// Scenario files: every shipped scenario loads; unknown keys and wrong types are errors that
// name the key; --set overrides any value (and task.<axis>.<field> edits the main subtask);
// the calibration defaults to the truth; the main subtask.

#include <unistd.h>

#include <algorithm>
#include <cmath>

#include <gtest/gtest.h>

#include "runner/firmware_setup.hpp"
#include "runner/scenario.hpp"
#include "runner/skill_settings.hpp"
#include "runner_test_util.hpp"
#include "skills/registry.hpp"

namespace visforce::test {
namespace {

using emu::ScenarioError;

const char kMinimal[] = R"(
[scenario]
name = "minimal"
[plant.workpiece]
type = "corner"
[task]
program = """
TASK a { task frame: fixed x: velocity 5 mm/s until relative distance > 20 mm }
TASK b { task frame: fixed y: force 10 N until relative distance > 100 mm }
"""
)";

std::string error_of(const std::string& text, const std::vector<std::string>& sets = {}) {
  try {
    emu::parse_scenario(text, "test.toml", sets);
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "";
}

TEST(ScenarioLoader, EveryShippedScenarioLoads) {
  const auto names = all_scenarios();
  ASSERT_GE(names.size(), 9u);
  for (const char* required : {"sine_feedback", "sine_feedforward", "corner_force_only", "corner_vision",
                               "alignment_rectangle", "traded_eol", "guarded_approach", "door_polishing",
                               "constant_curved"}) {
    EXPECT_NE(std::find(names.begin(), names.end(), required), names.end()) << required;
  }
  for (const std::string& n : names) {
    SCOPED_TRACE(n);
    const emu::Scenario s = emu::load_scenario(scenario_path(n));
    EXPECT_EQ(s.name, n);
    EXPECT_FALSE(s.book.empty());
    const emu::FirmwareSetup f = emu::make_firmware_setup(s, emu::ImageWindow{}, -200.0);
    EXPECT_GT(f.program->subtask_count, 0);
  }
}

TEST(ScenarioLoader, UnknownKeysAreNamed) {
  const std::string e = error_of(std::string(kMinimal) + "\n[plant.tool]\nlenght_mm = 5\n");
  EXPECT_NE(e.find("unknown key 'plant.tool.lenght_mm'"), std::string::npos) << e;
  EXPECT_NE(error_of(kMinimal, {"plant.tool.bogus=1"}).find("plant.tool.bogus"), std::string::npos);
}

TEST(ScenarioLoader, WrongTypesAndValuesAreNamed) {
  std::string e = error_of(std::string(kMinimal) + "\n[plant.tool]\nradius_mm = \"big\"\n");
  EXPECT_NE(e.find("plant.tool.radius_mm: expected a number"), std::string::npos) << e;
  e = error_of(std::string(kMinimal) + "\n[plant.sensor]\nnoise = \"loud\"\n");
  EXPECT_NE(e.find("plant.sensor.noise"), std::string::npos) << e;
  e = error_of("[scenario]\nname = \"x\"\n[task]\nprogram = \"\"\"TASK a { x: velocity 5 mm/s }\"\"\"\n");
  EXPECT_TRUE(e.empty()) << e;  // the program is checked when the firmware is set up
  e = error_of("[scenario\nname = 1");
  EXPECT_NE(e.find("test.toml:1"), std::string::npos) << e;
}

TEST(ScenarioLoader, SetOverridesAnyValue) {
  const emu::Scenario s = emu::parse_scenario(
      kMinimal, "test.toml",
      {"plant.tool.friction=0.1", "plant.camera.mounting=e3", "scenario.seed=7", "plant.start.point_wp=[1.5, -2]",
       "firmware.vision.n_lines=11"});
  EXPECT_EQ(s.tool.contact.friction, 0.1);
  EXPECT_EQ(s.camera.mounting, "e3");
  EXPECT_EQ(s.runner.seed, 7u);
  EXPECT_EQ(s.start.point_wp, Vec2(1.5, -2.0));
  EXPECT_EQ(s.firmware.n_lines, 11);
  EXPECT_NE(error_of(kMinimal, {"plant.tool.friction"}).find("expected key=value"), std::string::npos);
  EXPECT_NE(error_of(kMinimal, {"scenario.name.sub=1"}).find("is not a table"), std::string::npos);
}

TEST(ScenarioLoader, CalibrationDefaultsToTheTruth) {
  const emu::Scenario a = emu::parse_scenario(std::string(kMinimal) + "\n[plant.tool]\nradius_mm = 10.0\n", "t");
  EXPECT_EQ(a.calib.tool.contact.radius, 10.0);
  const emu::Scenario b = emu::parse_scenario(
      std::string(kMinimal) + "\n[plant.tool]\nradius_mm = 10.0\n[calibration.tool]\nradius_mm = 11.0\n", "t");
  EXPECT_EQ(b.tool.contact.radius, 10.0);
  EXPECT_EQ(b.calib.tool.contact.radius, 11.0);
  const emu::FirmwareSetup f = emu::make_firmware_setup(b, emu::ImageWindow{}, -200.0);
  EXPECT_EQ(f.config.tool.radius_mm, 11.0);  // the firmware gets the calibration
  // A key that only the truth has is not a calibration key.
  EXPECT_NE(error_of(std::string(kMinimal) + "\n[calibration.sensor]\nnoise = \"book\"\n").find("calibration.sensor.noise"),
            std::string::npos);
}

TEST(ScenarioLoader, LapsSetTheMainSubtasksDistanceFromTheToolPathLength) {
  emu::Scenario s = emu::parse_scenario(kMinimal, "t", {"task.laps=2"});
  EXPECT_EQ(s.task.laps, 2.0);
  const emu::FirmwareSetup f = emu::make_firmware_setup(s, emu::ImageWindow{}, -200.0, 512.5);
  EXPECT_NEAR(f.program->subtasks[f.main_subtask].until.items[0].value, 1025.0, 1e-9);
  // No outline to go round: a clear error, not a silent default.
  EXPECT_THROW(emu::make_firmware_setup(s, emu::ImageWindow{}, -200.0, 0.0), ScenarioError);
  EXPECT_NE(error_of(std::string(kMinimal) + "laps = -1\n").find("task.laps"), std::string::npos);
  // A start at an arc length of the outline; only finite values.
  const emu::Scenario t = emu::parse_scenario(kMinimal, "t", {"plant.start.s_mm=120.5"});
  EXPECT_EQ(t.start.s_mm, 120.5);
  EXPECT_FALSE(std::isfinite(emu::parse_scenario(kMinimal, "t").start.s_mm));
}

TEST(ScenarioLoader, MainSubtaskAndTaskOverrides) {
  emu::Scenario s = emu::parse_scenario(kMinimal, "t", {"task.y.force=12", "task.y.gain=3", "task.until.relative_distance=40"});
  emu::FirmwareSetup f = emu::make_firmware_setup(s, emu::ImageWindow{}, -200.0);
  EXPECT_EQ(f.main_subtask, 1);  // the longest `until relative distance`
  EXPECT_EQ(f.normal_axis, 1);
  const tff::SubtaskSpec& b = f.program->subtasks[1];
  EXPECT_EQ(b.dir[1].force.setpoint, 12.0);
  EXPECT_EQ(b.dir[1].force.gain, 3.0);
  EXPECT_EQ(b.until.items[0].value, 40.0);
  EXPECT_EQ(f.desired_force_n, 12.0);
  EXPECT_EQ(f.program->subtasks[0].dir[0].velocity, 5.0);  // other subtasks unchanged

  s = emu::parse_scenario(kMinimal, "t", {"task.x.force=5"});
  EXPECT_THROW(emu::make_firmware_setup(s, emu::ImageWindow{}, -200.0), ScenarioError);  // x of b is a velocity direction
  s = emu::parse_scenario(kMinimal, "t", {"task.y.velocity=5"});
  EXPECT_THROW(emu::make_firmware_setup(s, emu::ImageWindow{}, -200.0), ScenarioError);  // y of b is a force direction
  s = emu::parse_scenario(std::string(kMinimal) + "main = \"a\"\n", "t", {"task.x.velocity=75"});
  f = emu::make_firmware_setup(s, emu::ImageWindow{}, -200.0);
  EXPECT_EQ(f.main_subtask, 0);
  EXPECT_EQ(f.program->subtasks[0].dir[0].velocity, 75.0);
  s = emu::parse_scenario(std::string(kMinimal) + "main = \"c\"\n", "t");
  EXPECT_THROW(emu::make_firmware_setup(s, emu::ImageWindow{}, -200.0), ScenarioError);
  s = emu::parse_scenario(kMinimal, "t", {"task.y.gain=-1"});
  EXPECT_THROW(emu::make_firmware_setup(s, emu::ImageWindow{}, -200.0), ScenarioError);  // validate()
  // Not a direction: an ordinary (unknown) scenario key.
  EXPECT_NE(error_of(kMinimal, {"task.q.velocity=1"}).find("unknown key 'task.q.velocity'"), std::string::npos);
}

TEST(ScenarioLoader, TheBooksSineTaskAt75) {
  // The issue's example: --set task.x.velocity=75 on the §6.3 program.
  const emu::Scenario s = emu::load_scenario(scenario_path("sine_feedforward"), {"task.x.velocity=75"});
  const emu::FirmwareSetup f = emu::make_firmware_setup(s, emu::ImageWindow{}, -200.0);
  EXPECT_EQ(f.main_title, "EXAMPLE: Planar contour following");
  EXPECT_EQ(f.program->subtasks[f.main_subtask].dir[0].velocity, 75.0);
}

TEST(ScenarioLoader, TheAdaptiveSineTaskAndItsSpeedLimit) {
  const emu::Scenario s = emu::load_scenario(scenario_path("sine_adaptive"));
  EXPECT_EQ(s.firmware.task_speed_mm_s, 160.0);
  const emu::FirmwareSetup f = emu::make_firmware_setup(s, emu::ImageWindow{}, -200.0);
  EXPECT_TRUE(f.program->subtasks[f.main_subtask].dir[0].adaptive);
  EXPECT_FALSE(f.program->subtasks[f.main_subtask - 1].dir[0].adaptive);  // the lead-in keeps 25 mm/s
  EXPECT_EQ(f.config.safety.task.max_linear_speed_mm_s, 160.0);
  // --set task.x.adaptive turns it on for a constant-speed program, off here.
  const emu::Scenario c = emu::load_scenario(scenario_path("sine_feedforward"), {"task.x.adaptive=1"});
  EXPECT_TRUE(emu::make_firmware_setup(c, emu::ImageWindow{}, -200.0).program->subtasks[f.main_subtask].dir[0].adaptive);
  EXPECT_NE(error_of(kMinimal, {"firmware.safety.task_speed_mm_s=300"}).find("(0, 250] mm/s"), std::string::npos);
  EXPECT_NE(error_of(kMinimal, {"firmware.safety.task_speed_mm_s=0"}).find("task_speed_mm_s"), std::string::npos);
}

TEST(ScenarioLoader, SkillParameters) {
  const emu::Scenario s = emu::parse_scenario(
      std::string(kMinimal) + "\n[firmware.skills]\ncurvature_m = 11\ncompliance_in_feedforward = false\n"
                              "[firmware.skills.corner]\nv_corner = 7.5\n",
      "t");
  ASSERT_EQ(s.firmware.skills.size(), 3u);
  emu::apply_skill_settings(s.firmware.skills, "t");
  EXPECT_EQ(skills::skill_parameters().curvature_m, 11);
  EXPECT_FALSE(skills::skill_parameters().compliance_in_feedforward);
  EXPECT_EQ(skills::skill_parameters().corner.v_corner, 7.5);
  emu::apply_skill_settings({}, "t");  // back to the defaults
  EXPECT_EQ(skills::skill_parameters().curvature_m, skills::SkillParameters{}.curvature_m);
  EXPECT_NE(error_of(std::string(kMinimal) + "\n[firmware.skills]\ncorner.v_cornr = 1\n").find("firmware.skills.corner.v_cornr"),
            std::string::npos);
  EXPECT_GT(emu::skill_setting_keys().size(), 40u);
}

TEST(ScenarioLoader, BadProgramsReportTheirPosition) {
  const std::string text = R"(
[scenario]
name = "bad"
[task]
program = """
TASK a { task frame: fixed x: velocity 5 mm until time > 1 s }
"""
)";
  const emu::Scenario s = emu::parse_scenario(text, "bad.toml");
  try {
    emu::make_firmware_setup(s, emu::ImageWindow{}, -200.0);
    FAIL() << "no error";
  } catch (const ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.toml: task.program:1:42: wrong unit"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace visforce::test
