// The Unix-socket virtual CAN bus: several nodes in one process and across processes, its
// private directory, flow control, fault injection and bus-off.
#include <gtest/gtest.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "hal/posix/posix_clock.hpp"
#include "hal/posix/unix_can_bus.hpp"

namespace {

using visforce::TimeUs;

using namespace visforce::hal;
using namespace visforce::hal::posix;
namespace fs = std::filesystem;

class UnixCanBusTest : public ::testing::Test {
 protected:
  void SetUp() override {
    char tmpl[] = "/tmp/visforce-vcan-test-XXXXXX";
    ASSERT_NE(::mkdtemp(tmpl), nullptr);
    root_ = tmpl;
    ::chmod(root_.c_str(), 0700);
    opts_.root = root_;
  }
  void TearDown() override { fs::remove_all(root_); }

  std::unique_ptr<UnixCanPort> join(const std::string& bus = "test") {
    return std::make_unique<UnixCanPort>(bus, opts_);
  }
  static bool receive_within(UnixCanPort& p, CanFrame& f, TimeUs timeout_us = 500'000) {
    const TimeUs end = monotonic_now_us() + timeout_us;
    while (monotonic_now_us() < end) {
      if (p.receive(f) == HalStatus::ok) return true;
      p.wait_readable(10'000);
    }
    return false;
  }

  std::string root_;
  UnixCanOptions opts_;
};


TEST_F(UnixCanBusTest, EveryOtherNodeGetsTheFrame) {
  auto a = join();
  auto b = join();
  auto c = join();
  EXPECT_EQ(a->peer_count(), 2u);
  const TimeUs before = monotonic_now_us();
  CanFrame ext = make_frame(0x1ABCDEF, {1, 2, 3, 4, 5, 6, 7, 8});
  ext.can_id |= kCanEffFlag;
  ASSERT_EQ(a->send(ext, monotonic_now_us() + 100'000), HalStatus::ok);
  for (auto* p : {b.get(), c.get()}) {
    CanFrame f;
    ASSERT_TRUE(receive_within(*p, f));
    EXPECT_TRUE(same_frame(f, ext));
    EXPECT_GE(f.timestamp_us, before);
    EXPECT_LE(f.timestamp_us, monotonic_now_us());
  }
  CanFrame f;
  EXPECT_EQ(a->receive(f), HalStatus::empty);  // no echo
  EXPECT_EQ(a->stats().tx_frames, 1u);
  EXPECT_EQ(b->stats().rx_frames, 1u);
}

TEST_F(UnixCanBusTest, DirectoryIsPrivate) {
  auto a = join("private");
  struct stat st {};
  ASSERT_EQ(::stat(a->directory().c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0700u);
  ASSERT_EQ(::stat(a->socket_path().c_str(), &st), 0);
  EXPECT_TRUE(S_ISSOCK(st.st_mode));
  EXPECT_EQ(st.st_mode & 0077, 0u);
  EXPECT_EQ(a->directory(), root_ + "/private");
}

TEST_F(UnixCanBusTest, RefusesADirectoryOthersCanEnter) {
  fs::create_directory(root_ + "/open");
  ::chmod((root_ + "/open").c_str(), 0755);
  EXPECT_THROW(join("open"), std::runtime_error);
  EXPECT_THROW(join("../escape"), std::invalid_argument);
  EXPECT_THROW(join(""), std::invalid_argument);
  EXPECT_THROW(join(std::string(33, 'x')), std::invalid_argument);
}

TEST_F(UnixCanBusTest, LeavingNodesAndDeadSocketsDisappear) {
  auto a = join();
  {
    auto b = join();
    EXPECT_EQ(a->peer_count(), 1u);
  }
  EXPECT_EQ(a->peer_count(), 0u);
  // A socket file nobody is bound to (a node that crashed) is removed when found.
  const std::string stale = a->directory() + "/999999-0.sock";
  {
    const int fd = ::socket(AF_UNIX, SOCK_DGRAM, 0);
    sockaddr_un addr{};
    addr.sun_family = AF_UNIX;
    std::snprintf(addr.sun_path, sizeof addr.sun_path, "%s", stale.c_str());
    ASSERT_EQ(::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0);
    ::close(fd);
  }
  EXPECT_EQ(a->peer_count(), 0u);
  EXPECT_FALSE(fs::exists(stale));
}

TEST_F(UnixCanBusTest, FramesCrossProcesses) {
  auto parent = join("xproc");
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    int code = 1;
    try {
      UnixCanPort child("xproc", opts_);
      for (int i = 0; i < 200 && child.peer_count() == 0; ++i) ::usleep(1000);
      code = 0;
      for (std::uint8_t i = 0; i < 50; ++i) {
        if (child.send(make_frame(0x100u + i, {i, static_cast<std::uint8_t>(i * 3)}), monotonic_now_us() + 1'000'000) !=
            HalStatus::ok) {
          code = 2;
        }
      }
    } catch (...) {
      code = 3;
    }
    std::_Exit(code);
  }
  int got = 0;
  CanFrame f;
  while (got < 50 && receive_within(*parent, f, 2'000'000)) {
    EXPECT_EQ(f.can_id, 0x100u + static_cast<std::uint32_t>(got));
    EXPECT_EQ(f.data[1], static_cast<std::uint8_t>(got * 3));
    ++got;
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  EXPECT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0);
  EXPECT_EQ(got, 50);  // the sender waited for room whenever the receive queue was full
}

TEST_F(UnixCanBusTest, AFullPeerMakesTheSenderMissItsDeadline) {
  auto a = join();
  auto b = join();
  int ok = 0;
  HalStatus last = HalStatus::ok;
  for (int i = 0; i < 40 && last == HalStatus::ok; ++i) {
    last = a->send(make_frame(0x10, {1}), monotonic_now_us() + 2000);
    ok += last == HalStatus::ok;
  }
  EXPECT_EQ(last, HalStatus::deadline_missed);  // b never reads
  EXPECT_GE(ok, 5);
  EXPECT_EQ(a->stats().tx_deadline_missed, 1u);
}

TEST_F(UnixCanBusTest, FiltersApplyOnReceive) {
  auto a = join();
  auto b = join();
  const CanFilter f0 = std_filter(0x200, 0x7F0);
  b->set_filters(&f0, 1);
  a->send(make_frame(0x123, {}), monotonic_now_us() + 100'000);
  a->send(make_frame(0x20A, {9}), monotonic_now_us() + 100'000);
  CanFrame f;
  ASSERT_TRUE(receive_within(*b, f));
  EXPECT_EQ(f.can_id, 0x20Au);
  EXPECT_EQ(b->receive(f), HalStatus::empty);
}

TEST_F(UnixCanBusTest, InjectedFaults) {
  auto a = join();
  UnixCanOptions lossy = opts_;
  lossy.faults.corrupt_rate = 1.0;
  UnixCanPort b("test", lossy);
  UnixCanOptions slow = opts_;
  slow.faults.delay_rate = 1.0;
  slow.faults.delay_us = 30'000;
  UnixCanPort c("test", slow);
  UnixCanOptions deaf = opts_;
  deaf.faults.drop_rate = 1.0;
  UnixCanPort d("test", deaf);
  const TimeUs t0 = monotonic_now_us();
  ASSERT_EQ(a->send(make_frame(0x42, {1, 2}), t0 + 100'000), HalStatus::ok);
  CanFrame f;
  ASSERT_TRUE(receive_within(b, f));
  EXPECT_TRUE(f.is_error());
  EXPECT_EQ(f.can_id & kCanErrProt, kCanErrProt);
  ASSERT_TRUE(receive_within(c, f));
  EXPECT_EQ(f.can_id, 0x42u);
  EXPECT_GE(monotonic_now_us() - t0, 30'000);
  EXPECT_GE(f.timestamp_us - t0, 30'000);
  ::usleep(20'000);
  EXPECT_EQ(d.receive(f), HalStatus::empty);
}

TEST_F(UnixCanBusTest, ForcedBusOff) {
  auto a = join();
  auto b = join();
  a->force_bus_off(100'000);
  EXPECT_EQ(a->state(), CanBusState::bus_off);
  EXPECT_EQ(a->send(make_frame(0x1, {}), monotonic_now_us() + 100'000), HalStatus::bus_off);
  CanFrame f;
  ASSERT_EQ(a->receive(f), HalStatus::ok);
  EXPECT_EQ(f.can_id & kCanErrBusOff, kCanErrBusOff);
  b->send(make_frame(0x2, {}), monotonic_now_us() + 100'000);
  ::usleep(130'000);
  ASSERT_EQ(a->receive(f), HalStatus::ok);  // the restart report; 0x2 was lost while off
  EXPECT_EQ(f.can_id & kCanErrRestarted, kCanErrRestarted);
  EXPECT_EQ(a->receive(f), HalStatus::empty);
  EXPECT_EQ(a->state(), CanBusState::error_active);
  EXPECT_EQ(a->stats().bus_off_events, 1u);
}

TEST(UnixCanBusNames, DefaultRootIsPerUser) {
  const std::string r = UnixCanPort::default_root();
  if (std::getenv("XDG_RUNTIME_DIR") == nullptr || *std::getenv("XDG_RUNTIME_DIR") == '\0') {
    EXPECT_EQ(r, "/tmp/visforce-vcan-" + std::to_string(::getuid()));
  } else {
    EXPECT_EQ(r, std::string(std::getenv("XDG_RUNTIME_DIR")) + "/visforce-vcan");
  }
  EXPECT_TRUE(UnixCanPort::valid_bus_name("emu-1.test_bus"));
  EXPECT_FALSE(UnixCanPort::valid_bus_name("a/b"));
  EXPECT_FALSE(UnixCanPort::valid_bus_name(".."));
}

}  // namespace
