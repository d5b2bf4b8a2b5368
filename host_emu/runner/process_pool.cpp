#include "runner/process_pool.hpp"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <map>
#include <stdexcept>
#include <thread>

#include "hal/posix/cpu_affinity.hpp"

extern char** environ;

namespace visforce::emu {
namespace {

pid_t spawn(const ProcessJob& job) {
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, STDOUT_FILENO, job.log_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&fa, STDOUT_FILENO, STDERR_FILENO);
  std::vector<char*> argv;
  for (const std::string& a : job.argv) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  pid_t pid = -1;
  const int err = posix_spawn(&pid, argv[0], &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  if (err != 0) throw std::runtime_error("cannot start " + job.argv[0] + ": " + std::strerror(err));
  return pid;
}

}  // namespace

void run_processes(const std::vector<ProcessJob>& jobs, int parallel,
                   const std::function<void(std::size_t, int)>& on_done, double timeout_s) {
  using SteadyClock = std::chrono::steady_clock;
  struct Running {
    std::size_t index;
    SteadyClock::time_point deadline;
    bool killed = false;
  };
  const std::size_t limit = static_cast<std::size_t>(std::max(1, parallel));
  std::map<pid_t, Running> running;
  std::size_t next = 0;
  while (next < jobs.size() || !running.empty()) {
    while (running.size() < limit && next < jobs.size()) {
      const auto deadline = timeout_s > 0.0 ? SteadyClock::now() + std::chrono::duration_cast<SteadyClock::duration>(std::chrono::duration<double>(timeout_s))
                                            : SteadyClock::time_point::max();
      running[spawn(jobs[next])] = Running{next, deadline};
      ++next;
    }
    int st = 0;
    const pid_t pid = ::waitpid(-1, &st, timeout_s > 0.0 ? WNOHANG : 0);
    if (pid < 0) {
      if (errno == EINTR) continue;
      throw std::runtime_error(std::string("waitpid: ") + std::strerror(errno));
    }
    if (pid == 0) {  // none ended: kill the ones past their time, look again shortly
      const auto now = SteadyClock::now();
      for (auto& [p, r] : running) {
        if (!r.killed && now > r.deadline) {
          ::kill(p, SIGKILL);
          r.killed = true;
        }
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
      continue;
    }
    const auto it = running.find(pid);
    if (it == running.end()) continue;
    const Running r = it->second;
    running.erase(it);
    on_done(r.index, r.killed ? kTimedOut : WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st));
  }
}

int usable_cpus() {
  const auto cpus = hal::posix::allowed_cpus();
  return cpus.empty() ? 1 : static_cast<int>(cpus.size());
}

std::string self_executable() {
  std::error_code ec;
  const std::filesystem::path p = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec) throw std::runtime_error("cannot find this executable (/proc/self/exe): " + ec.message());
  return p.string();
}

std::string shell_quote(const std::string& arg) {
  if (!arg.empty() && arg.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_-./=:,+@%") ==
                          std::string::npos) {
    return arg;
  }
  std::string o = "'";
  for (char c : arg) o += (c == '\'') ? std::string("'\\''") : std::string(1, c);
  return o + "'";
}

std::string command_line(const std::vector<std::string>& argv) {
  std::string s;
  for (const std::string& a : argv) s += (s.empty() ? "" : " ") + shell_quote(a);
  return s;
}

}  // namespace visforce::emu
