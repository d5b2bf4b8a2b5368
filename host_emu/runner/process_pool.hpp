#pragma once
// Runs command lines as child processes, up to `jobs` at a time (sweeps, campaigns): each
// child's stdout and stderr go to its own log file; `on_done` is called in the parent as each
// one ends, with its index and exit status (128 + signal when killed, kTimedOut when it ran
// past the time limit and was killed).

#include <cstddef>
#include <functional>
#include <string>
#include <vector>

namespace visforce::emu {

struct ProcessJob {
  std::vector<std::string> argv;  ///< argv[0]: the executable's path
  std::string log_path;
};

inline constexpr int kTimedOut = -1;

/// Throws std::runtime_error when a process cannot be started. `timeout_s` <= 0: no limit.
void run_processes(const std::vector<ProcessJob>& jobs, int parallel,
                   const std::function<void(std::size_t index, int exit_status)>& on_done, double timeout_s = 0.0);

/// The number of CPUs this process may use (at least 1).
int usable_cpus();

/// This executable's path (/proc/self/exe).
std::string self_executable();

/// Quotes an argument for a POSIX shell when it needs it.
std::string shell_quote(const std::string& arg);
/// The arguments as one shell command line (each quoted as needed).
std::string command_line(const std::vector<std::string>& argv);

}  // namespace visforce::emu
