// SocketCAN backend on a kernel interface (vcan0 by default, VISFORCE_CAN_IFACE to choose).
// Skips with instructions when the kernel has no CAN support or the interface does not exist.
#include <gtest/gtest.h>

#include <cstdlib>
#include <string>

#include "hal/posix/posix_clock.hpp"
#include "hal/posix/socketcan_port.hpp"

namespace {

using visforce::TimeUs;

using namespace visforce::hal;
using namespace visforce::hal::posix;

std::string iface() {
  const char* e = std::getenv("VISFORCE_CAN_IFACE");
  return e != nullptr && *e != '\0' ? e : "vcan0";
}

#define VF_REQUIRE_CAN()                                                                              \
  do {                                                                                                \
    std::string why;                                                                                  \
    if (!SocketCanPort::interface_exists(iface(), &why)) {                                            \
      GTEST_SKIP() << "no CAN interface exists (" << why << "). To run these tests create one: "      \
                   << "sudo modprobe vcan && sudo ip link add dev vcan0 type vcan && "                 \
                   << "sudo ip link set up vcan0 (or set VISFORCE_CAN_IFACE)";                        \
    }                                                                                                 \
  } while (0)

TEST(SocketCan, ReportsWhyWhenThereIsNoCan) {
  std::string why;
  const bool have = SocketCanPort::kernel_has_can(&why);
  if (!have) {
    EXPECT_NE(why.find("PF_CAN"), std::string::npos) << why;
    EXPECT_THROW(SocketCanPort("vcan0"), std::system_error);
  }
  EXPECT_FALSE(SocketCanPort::interface_exists("visforce-no-such-if", &why));
}

TEST(SocketCan, FramesRoundTripBetweenTwoSockets) {
  VF_REQUIRE_CAN();
  SocketCanPort a(iface());
  SocketCanPort b(iface());
  CanFrame f;
  f.can_id = 0x1ABCDEu | kCanEffFlag;
  f.len = 3;
  f.data[0] = 1;
  f.data[1] = 2;
  f.data[2] = 3;
  const TimeUs before = monotonic_now_us();
  ASSERT_EQ(a.send(f, before + 100'000), HalStatus::ok);
  ASSERT_TRUE(b.wait_readable(500'000));
  CanFrame g;
  ASSERT_EQ(b.receive(g), HalStatus::ok);
  EXPECT_TRUE(same_frame(f, g));
  EXPECT_GE(g.timestamp_us, before - 1000);
  EXPECT_LE(g.timestamp_us, monotonic_now_us() + 1000);
}

TEST(SocketCan, FiltersKeepOnlyTheSensorBlock) {
  VF_REQUIRE_CAN();
  SocketCanPort a(iface());
  SocketCanPort b(iface());
  const CanFilter block = std_filter(0x200, 0x7F0);
  ASSERT_EQ(b.set_filters(&block, 1), HalStatus::ok);
  CanFrame other;
  other.can_id = 0x123;
  CanFrame ours;
  ours.can_id = 0x205;
  ASSERT_EQ(a.send(other, monotonic_now_us() + 100'000), HalStatus::ok);
  ASSERT_EQ(a.send(ours, monotonic_now_us() + 100'000), HalStatus::ok);
  ASSERT_TRUE(b.wait_readable(500'000));
  CanFrame g;
  ASSERT_EQ(b.receive(g), HalStatus::ok);
  EXPECT_EQ(g.can_id, 0x205u);
  EXPECT_EQ(b.receive(g), HalStatus::empty);
}

}  // namespace
