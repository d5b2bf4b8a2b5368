// The deterministic in-process CAN bus: wire timing, arbitration, queues, deadlines, fault
// confinement, fault injection and its seed, bus-off and recovery.
#include <gtest/gtest.h>

#include <vector>

#include "hal/posix/inproc_can_bus.hpp"

namespace {

using visforce::TimeUs;

using namespace visforce::hal;
using namespace visforce::hal::posix;

CanFrame sff(std::uint32_t id, std::uint8_t len = 0) {
  CanFrame f;
  f.can_id = id;
  f.len = len;
  for (std::uint8_t i = 0; i < len; ++i) f.data[i] = static_cast<std::uint8_t>(i + 1);
  return f;
}

TEST(InProcessCanBus, FrameTimeAndLatency) {
  InProcessCanBus::Config cfg;
  cfg.bitrate = 500'000;
  cfg.latency_us = 3;
  InProcessCanBus bus(cfg);
  auto& a = bus.attach("a");
  auto& b = bus.attach("b");
  ASSERT_EQ(a.send(sff(0x123, 8), 1'000'000), HalStatus::ok);
  bus.advance_to(1000);
  CanFrame f;
  ASSERT_EQ(b.receive(f), HalStatus::ok);
  // 47 + 64 = 111 bits at 500 kbit/s = 222 µs on the wire, then 3 µs latency
  EXPECT_EQ(InProcessCanBus::frame_bits(sff(0x123, 8)), 111u);
  EXPECT_EQ(f.timestamp_us, 225);
  EXPECT_EQ(f.can_id, 0x123u);
  EXPECT_EQ(f.len, 8);
  EXPECT_EQ(a.receive(f), HalStatus::empty);  // no echo to the sender
  CanFrame ext;
  ext.can_id = 0x12345u | kCanEffFlag;
  EXPECT_EQ(InProcessCanBus::frame_bits(ext), 67u);
  CanFrame rtr = sff(0x10, 4);
  rtr.can_id |= kCanRtrFlag;
  EXPECT_EQ(InProcessCanBus::frame_bits(rtr), 47u);
}

TEST(InProcessCanBus, LowestIdentifierWinsArbitration) {
  InProcessCanBus bus({});
  auto& a = bus.attach("a");
  auto& b = bus.attach("b");
  auto& c = bus.attach("c");
  auto& rx = bus.attach("rx");
  CanFrame ext;
  ext.can_id = (0x100u << 18) | kCanEffFlag;  // same base id as 0x100, extended
  CanFrame remote = sff(0x100);
  remote.can_id |= kCanRtrFlag;
  ASSERT_EQ(a.send(ext, 10'000), HalStatus::ok);
  ASSERT_EQ(b.send(sff(0x300), 10'000), HalStatus::ok);
  ASSERT_EQ(c.send(remote, 10'000), HalStatus::ok);
  ASSERT_EQ(b.send(sff(0x050), 10'000), HalStatus::ok);  // behind 0x300 in b's FIFO
  ASSERT_EQ(a.send(sff(0x100), 10'000), HalStatus::ok);  // behind ext in a's FIFO
  bus.advance_to(5000);
  std::vector<std::uint32_t> order;
  CanFrame f;
  while (rx.receive(f) == HalStatus::ok) order.push_back(f.can_id);
  // Heads: ext(a), 0x300(b), remote 0x100(c): the standard remote frame beats the extended
  // frame with the same base; then ext; then a's next head 0x100 beats b's 0x300, and b's 0x050
  // waits behind 0x300 in b's FIFO.
  const std::vector<std::uint32_t> expected = {remote.can_id, ext.can_id, 0x100, 0x300, 0x050};
  EXPECT_EQ(order, expected);
  // Wire order is also time order, without gaps.
  EXPECT_EQ(bus.frames_on_wire(), 5u);
}

TEST(InProcessCanBus, DeadlineDropsFramesThatCannotStart) {
  InProcessCanBus::Config cfg;
  cfg.bitrate = 125'000;  // 47-bit frame = 376 µs
  InProcessCanBus bus(cfg);
  auto& a = bus.attach("a");
  auto& b = bus.attach("b");
  auto& rx = bus.attach("rx");
  ASSERT_EQ(a.send(sff(0x001), 10'000), HalStatus::ok);
  ASSERT_EQ(b.send(sff(0x002), 100), HalStatus::ok);  // loses arbitration, cannot start by 100 µs
  EXPECT_EQ(a.send(sff(0x003), -1), HalStatus::deadline_missed);  // already late
  bus.advance_to(2000);
  CanFrame f;
  ASSERT_EQ(rx.receive(f), HalStatus::ok);
  EXPECT_EQ(f.can_id, 0x001u);
  EXPECT_EQ(rx.receive(f), HalStatus::empty);
  EXPECT_EQ(b.stats().tx_deadline_missed, 1u);
  EXPECT_EQ(a.stats().tx_deadline_missed, 1u);
}

TEST(InProcessCanBus, FiltersAndOverruns) {
  InProcessCanBus::Config cfg;
  cfg.rx_capacity = 4;
  InProcessCanBus bus(cfg);
  auto& a = bus.attach("a");
  auto& b = bus.attach("b");
  const CanFilter only_2xx = std_filter(0x200, 0x700);
  b.set_filters(&only_2xx, 1);
  for (std::uint32_t id : {0x100u, 0x200u, 0x201u, 0x2FFu, 0x300u, 0x202u, 0x203u}) a.send(sff(id), 100'000);
  bus.advance_to(100'000);
  EXPECT_EQ(b.pending_rx(), 4u);
  EXPECT_EQ(b.stats().rx_overruns, 1u);  // the fifth matching frame found the queue full
  CanFrame f;
  b.receive(f);
  EXPECT_EQ(f.can_id, 0x200u);
}

TEST(InProcessCanBus, SameSeedSameFaults) {
  auto run = [](std::uint64_t seed) {
    InProcessCanBus::Config cfg;
    cfg.seed = seed;
    cfg.faults.drop_rate = 0.2;
    cfg.faults.corrupt_rate = 0.1;
    InProcessCanBus bus(cfg);
    auto& a = bus.attach("a");
    auto& b = bus.attach("b");
    std::vector<int> got;
    for (int i = 0; i < 400; ++i) {
      a.send(sff(0x100 + static_cast<std::uint32_t>(i % 8), 2), bus.now_us() + 100'000);
      bus.advance_to(bus.now_us() + 500);
      CanFrame f;
      while (b.receive(f) == HalStatus::ok) got.push_back(f.is_error() ? -1 : static_cast<int>(f.can_id));
    }
    return got;
  };
  const auto x = run(42);
  EXPECT_EQ(x, run(42));
  EXPECT_NE(x, run(43));
  int errors = 0;
  for (int v : x) errors += v == -1;
  const int delivered = static_cast<int>(x.size()) - errors;
  EXPECT_NEAR(delivered, 400 * 0.7, 40);
  EXPECT_NEAR(errors, 400 * 0.1, 20);
}

TEST(InProcessCanBus, CorruptionRaisesErrorCountersUntilBusOff) {
  InProcessCanBus::Config cfg;
  cfg.faults.corrupt_rate = 1.0;
  InProcessCanBus bus(cfg);
  auto& a = bus.attach("a");
  auto& b = bus.attach("b");
  std::vector<CanBusState> seen;
  for (int i = 0; i < 40 && a.state() != CanBusState::bus_off; ++i) {
    ASSERT_EQ(a.send(sff(0x10), bus.now_us() + 10'000), HalStatus::ok);
    bus.advance_to(bus.now_us() + 200);
    if (seen.empty() || seen.back() != a.state()) seen.push_back(a.state());
  }
  // TEC rises by 8 per corrupted frame: warning at 96 (12 frames), passive at 128, off past 255.
  const std::vector<CanBusState> expected = {CanBusState::error_active, CanBusState::error_warning,
                                             CanBusState::error_passive, CanBusState::bus_off};
  EXPECT_EQ(seen, expected);
  EXPECT_EQ(a.stats().bus_off_events, 1u);
  EXPECT_EQ(a.send(sff(0x10), bus.now_us() + 10'000), HalStatus::bus_off);
  // The receiver saw one CRC error frame per corrupted frame and counted them.
  int crc = 0;
  CanFrame f;
  while (b.receive(f) == HalStatus::ok) {
    if (f.is_error() && (f.can_id & kCanErrProt) != 0u) {
      ++crc;
      EXPECT_EQ(f.data[3], kCanErrProtLocCrcSeq);
    }
  }
  EXPECT_EQ(crc, 32);
  EXPECT_EQ(b.stats().rx_error_counter, 32);
  // The sender got state reports: warning, passive, bus-off.
  int reports = 0;
  while (a.receive(f) == HalStatus::ok) reports += f.is_error();
  EXPECT_EQ(reports, 3);
}

TEST(InProcessCanBus, ForcedBusOffRecoversAfterItsDuration) {
  InProcessCanBus bus({});
  auto& a = bus.attach("a");
  auto& b = bus.attach("b");
  bus.force_bus_off(a, 5000);
  EXPECT_EQ(a.state(), CanBusState::bus_off);
  EXPECT_EQ(a.send(sff(0x1), 100'000), HalStatus::bus_off);
  b.send(sff(0x2), 100'000);
  bus.advance_to(1000);
  CanFrame f;
  ASSERT_EQ(a.receive(f), HalStatus::ok);  // the bus-off report
  EXPECT_TRUE((f.can_id & kCanErrBusOff) != 0u);
  EXPECT_EQ(a.receive(f), HalStatus::empty);  // 0x2 was not heard while off
  ASSERT_TRUE(bus.next_event_us().has_value());
  EXPECT_EQ(*bus.next_event_us(), 5000);
  bus.advance_to(6000);
  EXPECT_EQ(a.state(), CanBusState::error_active);
  ASSERT_EQ(a.receive(f), HalStatus::ok);
  EXPECT_TRUE((f.can_id & kCanErrRestarted) != 0u);
  EXPECT_EQ(f.timestamp_us, 5000);
  EXPECT_EQ(a.send(sff(0x1), 100'000), HalStatus::ok);
}

TEST(InProcessCanBus, TapSeesEveryFrameInWireOrder) {
  InProcessCanBus bus({});
  auto& a = bus.attach("a");
  auto& b = bus.attach("b");
  std::vector<std::pair<TimeUs, std::string>> log;
  bus.set_tap([&log](const CanFrame& f, const InProcessCanBus::Node& n) { log.emplace_back(f.timestamp_us, n.name()); });
  a.send(sff(0x7, 1), 10'000);
  b.send(sff(0x6, 1), 10'000);
  bus.advance_to(10'000);
  ASSERT_EQ(log.size(), 2u);
  EXPECT_EQ(log[0].second, "b");  // 0x6 wins
  EXPECT_EQ(log[0].first, 55);    // 55 bits at 1 Mbit/s
  EXPECT_EQ(log[1].first, 110);
}

TEST(InProcessCanBus, DelayFaultDeliversLate) {
  InProcessCanBus::Config cfg;
  cfg.faults.delay_rate = 1.0;
  cfg.faults.delay_us = 700;
  InProcessCanBus bus(cfg);
  auto& a = bus.attach("a");
  auto& b = bus.attach("b");
  a.send(sff(0x5), 10'000);
  bus.advance_to(500);
  CanFrame f;
  EXPECT_EQ(b.receive(f), HalStatus::empty);
  bus.advance_to(800);
  ASSERT_EQ(b.receive(f), HalStatus::ok);
  EXPECT_EQ(f.timestamp_us, 47 + 700);
}

}  // namespace

// ---- windowed fault rules (the emulator's fault injection, host_emu/faults) ----

namespace {

using visforce::TimeUs;
using namespace visforce::hal;
using namespace visforce::hal::posix;

// Sends `n` frames from `tx`, one every 1 ms from t0, and returns the ids `rx` received.
std::vector<std::uint32_t> send_series(InProcessCanBus& bus, InProcessCanBus::Node& tx, InProcessCanBus::Node& rx,
                                       TimeUs t0, int n) {
  std::vector<std::uint32_t> got;
  for (int i = 0; i < n; ++i) {
    const TimeUs t = t0 + 1000 * i;
    bus.advance_to(t);
    EXPECT_EQ(tx.send(sff(0x100u + static_cast<std::uint32_t>(i)), t + 900), HalStatus::ok);
    bus.advance_to(t + 999);
    for (CanFrame f; rx.receive(f) == HalStatus::ok;) {
      if (!f.is_error()) got.push_back(f.can_id);
    }
  }
  return got;
}

TEST(InProcessCanBusRules, BurstLosesConsecutiveFramesFromTheWindowStartAndRepeats) {
  InProcessCanBus bus({});
  auto& a = bus.attach("a");
  auto& b = bus.attach("b");
  CanFaultRule r;
  r.kind = CanFaultRule::Kind::burst;
  r.burst_frames = 3;
  r.burst_period_us = 10'000;
  r.from_us = 5'000;
  r.to_us = 30'000;
  const std::size_t idx = bus.add_fault_rule(r);
  const auto got = send_series(bus, a, b, 0, 40);
  // Lost: frames 5, 6, 7 (burst at 5 ms), 15, 16, 17 (15 ms), 25, 26, 27 (25 ms); none after 30 ms.
  std::vector<std::uint32_t> expected;
  for (int i = 0; i < 40; ++i) {
    const bool lost = (i >= 5 && i <= 7) || (i >= 15 && i <= 17) || (i >= 25 && i <= 27);
    if (!lost) expected.push_back(0x100u + static_cast<std::uint32_t>(i));
  }
  EXPECT_EQ(got, expected);
  EXPECT_EQ(bus.fault_rule(idx).injected, 9u);
}

TEST(InProcessCanBusRules, DropCountAndSenderFilter) {
  InProcessCanBus bus({});
  auto& a = bus.attach("a");
  auto& b = bus.attach("b");
  CanFaultRule r;
  r.kind = CanFaultRule::Kind::drop;
  r.rate = 1.0;
  r.max_count = 2;
  r.sender = "b";  // frames from a are never touched
  bus.add_fault_rule(r);
  EXPECT_EQ(send_series(bus, a, b, 0, 5).size(), 5u);
  EXPECT_EQ(send_series(bus, b, a, 10'000, 5).size(), 3u);  // the first two from b lost, then the count is spent
}

TEST(InProcessCanBusRules, WrongIdReaddressesAndDelayDelays) {
  InProcessCanBus bus({});
  auto& a = bus.attach("a");
  auto& b = bus.attach("b");
  CanFaultRule w;
  w.kind = CanFaultRule::Kind::wrong_id;
  w.wrong_id = 0x7AB;
  w.from_us = 0;
  w.to_us = 500;
  bus.add_fault_rule(w);
  CanFaultRule d;
  d.kind = CanFaultRule::Kind::delay;
  d.delay_us = 5'000;
  d.from_us = 2'000;
  d.to_us = 3'000;
  bus.add_fault_rule(d);
  const auto got = send_series(bus, a, b, 0, 2);
  ASSERT_EQ(got.size(), 2u);
  EXPECT_EQ(got[0], 0x7ABu);  // sent at 0: re-addressed
  EXPECT_EQ(got[1], 0x101u);  // sent at 1 ms: after the window
  bus.advance_to(2'000);
  ASSERT_EQ(a.send(sff(0x200), 2'900), HalStatus::ok);
  bus.advance_to(6'000);
  CanFrame f;
  EXPECT_EQ(b.receive(f), HalStatus::empty);  // held 5 ms
  bus.advance_to(8'000);
  ASSERT_EQ(b.receive(f), HalStatus::ok);
  EXPECT_EQ(f.can_id, 0x200u);
  EXPECT_GE(f.timestamp_us, 7'000);
}

TEST(InProcessCanBusRules, ScheduledBusOffHappensOnTimeAndRestartsAtTheWindowEnd) {
  InProcessCanBus bus({});
  auto& a = bus.attach("a");
  bus.attach("b");
  bus.schedule_bus_off(a, 10'000, 5'000);
  ASSERT_TRUE(bus.next_event_us().has_value());
  EXPECT_EQ(*bus.next_event_us(), 10'000);
  bus.advance_to(9'999);
  EXPECT_EQ(a.state(), CanBusState::error_active);
  bus.advance_to(10'000);
  EXPECT_EQ(a.state(), CanBusState::bus_off);
  EXPECT_EQ(a.send(sff(0x1), 20'000), HalStatus::bus_off);
  EXPECT_EQ(bus.bus_offs_injected(), 1u);
  bus.advance_to(15'000);
  EXPECT_EQ(a.state(), CanBusState::error_active);
  EXPECT_EQ(a.send(sff(0x1), 20'000), HalStatus::ok);
}

TEST(InProcessCanBusRules, RulesDoNotChangeTheDrawsOfTheConfigFaults) {
  // CanFaultConfig's generator is the bus seed's alone: adding a rule (here one that never
  // hits) leaves the same frames dropped.
  auto run = [](bool with_rule) {
    InProcessCanBus::Config cfg;
    cfg.seed = 5;
    cfg.faults.drop_rate = 0.3;
    InProcessCanBus bus(cfg);
    auto& a = bus.attach("a");
    auto& b = bus.attach("b");
    if (with_rule) {
      CanFaultRule r;
      r.kind = CanFaultRule::Kind::drop;
      r.rate = 0.0;
      bus.add_fault_rule(r);
    }
    return send_series(bus, a, b, 0, 50);
  };
  EXPECT_EQ(run(false), run(true));
}

}  // namespace
