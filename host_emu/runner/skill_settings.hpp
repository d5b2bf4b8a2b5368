#pragma once
// The scenario section [firmware.skills]: the skill layer's own parameters
// (skills::SkillParameters, firmware/skills/registry.hpp) by dotted keys that mirror the struct,
// e.g. `contour_control.K_vs = 3.0`, `curvature_m = 11`, `corner.v_corner = 10.0`,
// `alignment.K_tilt = 0.8`, `guarded.v_vs_max = 60.0`, `search_step_mm = 4.0`.

#include <string>
#include <utility>
#include <vector>

namespace visforce::emu {

/// Every key [firmware.skills] accepts.
std::vector<std::string> skill_setting_keys();

/// Resets the skill parameters to their defaults and applies `settings` (key, value; booleans
/// as 0/1). Throws ScenarioError for an unknown key. Host side, before the partitions start.
void apply_skill_settings(const std::vector<std::pair<std::string, double>>& settings, const std::string& origin);

}  // namespace visforce::emu
