// Host stalls (docs/timing.md, "Host stalls"): when the host does not run the emulation at all —
// a hypervisor that deschedules the virtual CPU, here a SIGSTOP of the whole process — emulated
// time stands still for the stall instead of the world moving on without the controller, and
// the stall is reported in summary.json (timing.host_stalls). With the pause turned off the same
// freeze reaches the controller as missed deadlines.

#include <signal.h>

#include <chrono>
#include <filesystem>
#include <string>
#include <thread>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "emu_process.hpp"
#include "runner_test_util.hpp"

namespace visforce::test {
namespace {

constexpr int kFreezes = 3;
constexpr int kFreezeMs = 200;

// Runs sine_feedforward for 4 s in real time and freezes the process three times for 200 ms,
// from 1 s after it has opened its logs (the contour motion is under way by then).
nlohmann::json frozen_run(const std::string& dir, const std::string& pause_ms) {
  std::filesystem::remove_all(dir);
  Child c = spawn({VISFORCE_EMU_BINARY, "run", scenario_path("sine_feedforward"), "--out", dir, "--realtime", "--no-plots",
                   "--quiet", "--set", "scenario.duration_s=4", "--set", "runner.host_stall_pause_ms=" + pause_ms});
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (!std::filesystem::exists(dir + "/control.csv.part") && std::chrono::steady_clock::now() < give_up) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  std::this_thread::sleep_for(std::chrono::seconds(1));
  for (int i = 0; i < kFreezes; ++i) {
    ::kill(c.pid, SIGSTOP);
    std::this_thread::sleep_for(std::chrono::milliseconds(kFreezeMs));
    ::kill(c.pid, SIGCONT);
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
  }
  const int rc = c.wait(30.0);
  EXPECT_GE(rc, 0) << "the run did not end";
  return nlohmann::json::parse(read_file(dir + "/summary.json"));
}

bool fifo(const nlohmann::json& j) {
  return j["timing"]["control"]["scheduling"].get<std::string>().find("SCHED_FIFO") != std::string::npos;
}

TEST(HostStall, AFrozenEmulationPausesItsTimeInsteadOfTripping) {
  const std::string dir = temp_run_dir("host_stall");
  const nlohmann::json j = frozen_run(dir, "5");
  // Without real-time priority the threads resume in no defined order after a freeze, and the
  // partitions may run before the world has paused the clock.
  if (!fifo(j)) GTEST_SKIP() << "no SCHED_FIFO here: " << j["timing"]["control"]["scheduling"];
  const auto& t = j["timing"];
  EXPECT_TRUE(j["safety"]["reason"].is_null()) << j["safety"].dump();
  EXPECT_EQ(t["host_stalls"]["pause_beyond_ms"].get<double>(), 5.0);
  EXPECT_GE(t["host_stalls"]["count"].get<int>(), kFreezes);
  EXPECT_GE(t["host_stalls"]["total_ms"].get<double>(), kFreezes * kFreezeMs * 0.75);
  EXPECT_GE(t["host_stalls"]["max_ms"].get<double>(), kFreezeMs * 0.75);
  EXPECT_EQ(t["control"]["deadline_misses"].get<int>(), 0);
  EXPECT_EQ(t["vision"]["deadline_misses"].get<int>(), 0);
  EXPECT_LT(t["control"]["lateness_us"]["max"].get<int>(), 10'000);  // within a control period
  // Emulated time ran the full 4 s besides the stalls, which the wall time includes.
  EXPECT_NEAR(j["sim_time_s"].get<double>(), 4.0, 0.3);
  EXPECT_GE(j["wall_time_s"].get<double>(), j["sim_time_s"].get<double>() + kFreezes * kFreezeMs * 0.75e-3);
  std::filesystem::remove_all(dir);
}

TEST(HostStall, WithThePauseOffTheSameFreezeReachesTheController) {
  const std::string dir = temp_run_dir("host_stall_off");
  const nlohmann::json j = frozen_run(dir, "0");
  const auto& t = j["timing"];
  EXPECT_EQ(t["host_stalls"]["count"].get<int>(), 0);
  const bool stopped = j["safety"]["reason"].is_string();
  const int misses = t["control"]["deadline_misses"].get<int>();
  EXPECT_TRUE(stopped || misses > 0) << "a 200 ms freeze went unnoticed: " << t.dump();
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace visforce::test
