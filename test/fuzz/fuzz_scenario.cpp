// Fuzz target for the scenario loader (host_emu/runner/scenario.hpp): TOML text, optionally
// followed by a line "---" and override lines ("--fault ARG" or "key=value", one per line), goes
// through fault_overrides() and parse_scenario(), and a loaded scenario through
// make_firmware_setup() (the task program, frames, skill settings), as `visforce-emu check`
// does. Every problem must be a ScenarioError or FaultError with a message; anything else (a
// crash, another exception, UB, a hang) is a bug.
// fuzz-deps: visforce_emu_runner
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstdio>
#include <string>
#include <vector>

#include "faults/fault_spec.hpp"
#include "runner/firmware_setup.hpp"
#include "runner/scenario.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size > 64 * 1024) return 0;  // the shipped scenarios are a few kB
  const std::string input(reinterpret_cast<const char*>(data), size);
  std::string text = input;
  std::vector<std::string> overrides;
  if (const auto sep = input.find("\n---\n"); sep != std::string::npos) {
    text = input.substr(0, sep);
    std::size_t i = sep + 5;
    while (i <= input.size()) {
      std::size_t j = input.find('\n', i);
      if (j == std::string::npos) j = input.size();
      const std::string line = input.substr(i, j - i);
      i = j + 1;
      if (line.empty()) continue;
      if (line.rfind("--fault ", 0) == 0) {
        try {
          const auto o = visforce::emu::fault_overrides(line.substr(8));
          overrides.insert(overrides.end(), o.begin(), o.end());
        } catch (const visforce::emu::FaultError& e) {
          if (*e.what() == '\0') std::abort();
        }
      } else {
        overrides.push_back(line);
      }
      if (overrides.size() > 64) break;
    }
  }
  try {
    const visforce::emu::Scenario s = visforce::emu::parse_scenario(text, "fuzz.toml", overrides);
    visforce::emu::ImageWindow w;
    (void)visforce::emu::make_firmware_setup(s, w, -200.0);
  } catch (const visforce::emu::ScenarioError& e) {
    if (*e.what() == '\0') std::abort();  // an error must say what is wrong
  }
  return 0;
}
