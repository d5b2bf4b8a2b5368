#pragma once
// Runs visforce-emu as a child process (the interrupt and local-only tests), and reads a
// process's socket inodes from /proc.

#include <signal.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <set>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace visforce::test {

struct Child {
  pid_t pid = -1;
  /// Waits for the child; its exit status (128 + signal when killed), -1 on timeout.
  int wait(double timeout_s) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    for (;;) {
      int st = 0;
      const pid_t r = ::waitpid(pid, &st, WNOHANG);
      if (r == pid) {
        pid = -1;
        return WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
      }
      if (std::chrono::steady_clock::now() > end) return -1;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  }
  ~Child() {
    if (pid > 0) {
      ::kill(pid, SIGKILL);
      int st = 0;
      ::waitpid(pid, &st, 0);
    }
  }
};

inline Child spawn(const std::vector<std::string>& args) {
  std::vector<char*> argv;
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  Child c;
  c.pid = ::fork();
  if (c.pid < 0) throw std::runtime_error("fork failed");
  if (c.pid == 0) {
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  return c;
}

/// The inodes of the sockets process `pid` has open ("self" for this process).
inline std::set<std::string> socket_inodes(const std::string& pid) {
  std::set<std::string> out;
  for (const auto& e : std::filesystem::directory_iterator("/proc/" + pid + "/fd")) {
    std::error_code ec;
    const std::string target = std::filesystem::read_symlink(e.path(), ec).string();
    if (!ec && target.rfind("socket:[", 0) == 0) out.insert(target.substr(8, target.size() - 9));
  }
  return out;
}

/// The inodes listed in a /proc/net table (tcp, tcp6, udp, udp6, raw, raw6: column 10; unix: 7).
inline std::set<std::string> proc_net_inodes(const std::string& table) {
  std::set<std::string> out;
  std::ifstream in("/proc/net/" + table);
  std::string line;
  std::getline(in, line);  // header
  const std::size_t column = table == "unix" ? 6 : 9;
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    std::size_t i = 0;
    while (i < line.size()) {
      while (i < line.size() && line[i] == ' ') ++i;
      const std::size_t j = line.find(' ', i);
      if (i < line.size()) f.push_back(line.substr(i, j == std::string::npos ? std::string::npos : j - i));
      i = j == std::string::npos ? line.size() : j;
    }
    if (f.size() > column) out.insert(f[column]);
  }
  return out;
}

inline const std::vector<std::string>& ip_tables() {
  static const std::vector<std::string> t = {"tcp", "tcp6", "udp", "udp6", "raw", "raw6"};
  return t;
}

}  // namespace visforce::test
