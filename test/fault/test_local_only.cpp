// Local only: the virtual CAN bus lives in a private directory (0700, whatever the umask; an
// existing looser or foreign directory is refused), its sockets are Unix-domain (0600), and
// neither the bus nor the emulator opens an IP socket.

#include <sys/socket.h>
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <string>
#include <thread>

#include <gtest/gtest.h>

#include "emu_process.hpp"
#include "hal/posix/unix_can_bus.hpp"
#include "runner_test_util.hpp"

namespace visforce::test {
namespace {

using hal::posix::UnixCanOptions;
using hal::posix::UnixCanPort;

mode_t mode_of(const std::string& p) {
  struct stat st {};
  EXPECT_EQ(::lstat(p.c_str(), &st), 0) << p;
  return st.st_mode & 07777;
}

struct UmaskGuard {
  explicit UmaskGuard(mode_t m) : old(::umask(m)) {}
  ~UmaskGuard() { ::umask(old); }
  mode_t old;
};

std::string fresh_root(const std::string& tag) {
  const std::string root = temp_run_dir("vcan_" + tag) + "/root";
  return root;
}

TEST(LocalOnly, BusDirectoryIs0700WhateverTheUmask) {
  for (mode_t um : {mode_t{0}, mode_t{022}, mode_t{0700}, mode_t{0277}}) {
    SCOPED_TRACE(um);
    const std::string root = fresh_root("umask");
    UnixCanOptions o;
    o.root = root;
    std::string dir, sock;
    {
      UmaskGuard g(um);
      UnixCanPort p("bus0", o);
      dir = p.directory();
      sock = p.socket_path();
      EXPECT_EQ(mode_of(root), 0700u);
      EXPECT_EQ(mode_of(dir), 0700u);
      EXPECT_EQ(mode_of(sock) & 0777, 0600u);
    }
    std::filesystem::remove_all(std::filesystem::path(root).parent_path());
  }
}

TEST(LocalOnly, RefusesAnExistingDirectoryWithLooserPermissions) {
  for (mode_t m : {mode_t{0755}, mode_t{0710}, mode_t{0701}, mode_t{0770}}) {
    const std::string root = fresh_root("loose");
    std::filesystem::create_directories(root);
    ASSERT_EQ(::chmod(root.c_str(), m), 0);
    UnixCanOptions o;
    o.root = root;
    try {
      UnixCanPort p("bus0", o);
      ADD_FAILURE() << "accepted mode " << std::oct << m;
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find("accessible to other users"), std::string::npos) << e.what();
    }
    // Nothing was created inside it.
    EXPECT_FALSE(std::filesystem::exists(root + "/bus0"));
    std::filesystem::remove_all(std::filesystem::path(root).parent_path());
  }
}

TEST(LocalOnly, RefusesASymlinkedDirectory) {
  const std::string base = temp_run_dir("vcan_symlink");
  std::filesystem::create_directories(base + "/real");
  ASSERT_EQ(::chmod((base + "/real").c_str(), 0700), 0);
  std::filesystem::create_directory_symlink(base + "/real", base + "/root");
  UnixCanOptions o;
  o.root = base + "/root";
  EXPECT_THROW(UnixCanPort("bus0", o), std::runtime_error);
  std::filesystem::remove_all(base);
}

TEST(LocalOnly, BusSocketsAreUnixDomainAndNoIpSocketIsOpen) {
  const std::string root = fresh_root("family");
  UnixCanOptions o;
  o.root = root;
  UnixCanPort a("bus0", o), b("bus0", o);
  const std::uint8_t data[3] = {1, 2, 3};
  const hal::CanFrame f = hal::make_std_frame(0x123, data, 3);
  ASSERT_EQ(a.send(f, INT64_MAX), hal::HalStatus::ok);
  const std::set<std::string> mine = socket_inodes("self");
  ASSERT_GE(mine.size(), 2u);
  const std::set<std::string> unix_inodes = proc_net_inodes("unix");
  for (const std::string& inode : mine) {
    EXPECT_TRUE(unix_inodes.count(inode)) << "socket " << inode << " is not a Unix-domain socket";
  }
  for (const std::string& t : ip_tables()) {
    for (const std::string& inode : proc_net_inodes(t)) EXPECT_FALSE(mine.count(inode)) << "IP socket in /proc/net/" << t;
  }
  // And by the socket's own account.
  for (const auto& e : std::filesystem::directory_iterator("/proc/self/fd")) {
    std::error_code ec;
    const std::string target = std::filesystem::read_symlink(e.path(), ec).string();
    if (ec || target.rfind("socket:", 0) != 0) continue;
    sockaddr_storage sa{};
    socklen_t len = sizeof sa;
    const int fd = std::stoi(e.path().filename().string());
    ASSERT_EQ(::getsockname(fd, reinterpret_cast<sockaddr*>(&sa), &len), 0);
    EXPECT_EQ(sa.ss_family, AF_UNIX);
  }
  std::filesystem::remove_all(std::filesystem::path(root).parent_path());
}

TEST(LocalOnly, TheEmulatorOpensNoIpSocket) {
  // A real-time run (threads, bus, writer) as a separate process; its sockets (if any) while it
  // runs, against the kernel's IP tables.
  const std::string dir = temp_run_dir("noip");
  Child c = spawn({VISFORCE_EMU_BINARY, "run", scenario_path("sine_feedforward"), "--out", dir, "--realtime", "--no-plots",
                   "--quiet"});
  std::this_thread::sleep_for(std::chrono::milliseconds(700));
  const std::set<std::string> its = socket_inodes(std::to_string(c.pid));
  for (const std::string& t : ip_tables()) {
    for (const std::string& inode : proc_net_inodes(t)) EXPECT_FALSE(its.count(inode)) << "IP socket in /proc/net/" << t;
  }
  ::kill(c.pid, SIGINT);
  EXPECT_EQ(c.wait(20.0), 130);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace visforce::test
