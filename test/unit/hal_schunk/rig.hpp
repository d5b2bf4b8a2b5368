#pragma once
// Lockstep test rig: the SCHUNK driver and the sensor node on an in-process CAN bus, stepped in
// simulated time (no sleeping, no threads), plus a CanPort decorator for tampering with frames.

#include <functional>
#include <optional>
#include <vector>

#include "hal/posix/inproc_can_bus.hpp"
#include "sensors/schunk_node.hpp"
#include "schunk/driver.hpp"

namespace visforce::test {

/// Wraps a CanPort: frames in either direction can be rewritten or swallowed, sends failed.
class TamperPort final : public hal::CanPort {
 public:
  explicit TamperPort(hal::CanPort& inner) : inner_(inner) {}
  std::function<bool(hal::CanFrame&)> on_receive;  ///< false: swallow the frame
  bool fail_sends = false;

  hal::HalStatus send(const hal::CanFrame& f, TimeUs deadline) override {
    if (fail_sends) return hal::HalStatus::deadline_missed;
    return inner_.send(f, deadline);
  }
  hal::HalStatus receive(hal::CanFrame& out) override {
    for (;;) {
      const hal::HalStatus s = inner_.receive(out);
      if (s != hal::HalStatus::ok || !on_receive || on_receive(out)) return s;
    }
  }
  hal::HalStatus set_filters(const hal::CanFilter* f, std::size_t n) override { return inner_.set_filters(f, n); }
  hal::CanBusState state() const override { return inner_.state(); }
  hal::CanStats stats() const override { return inner_.stats(); }

 private:
  hal::CanPort& inner_;
};

struct Rig {
  static constexpr TimeUs kPeriodUs = 10'000;

  explicit Rig(hal::schunk::DriverConfig dcfg = {}, emu::SchunkNodeConfig ncfg = emu::ft450_45(),
               hal::posix::InProcessCanBus::Config bcfg = {})
      : bus(bcfg),
        master(bus.attach("controller")),
        sensor(bus.attach("schunk")),
        tamper(master),
        node(sensor, std::move(ncfg)),
        driver(tamper, dcfg) {}

  /// Runs bus and node through every event up to `t_end`.
  void run_until(TimeUs t_end) {
    for (;;) {
      std::optional<TimeUs> next = bus.next_event_us();
      const auto n = node.next_event_us();
      if (n && (!next || *n < *next)) next = n;
      if (!next || *next > t_end) break;
      const TimeUs at = std::max(*next, bus.now_us());
      bus.advance_to(at);
      node.step(at);
    }
    bus.advance_to(t_end);
    node.step(t_end);
  }

  /// One control period: the driver's cycle at `t`, then the bus runs to the next period.
  void cycle() {
    run_until(t);
    driver.cycle(t);
    t += kPeriodUs;
  }

  /// Starts the driver and cycles until it runs and the first sample is in (or `max` cycles).
  bool start(int max_cycles = 60) {
    run_until(t);
    driver.start(t);
    for (int i = 0; i < max_cycles; ++i) {
      cycle();
      if (driver.running() && driver.stats().samples > 0) return true;
    }
    return false;
  }

  hal::posix::InProcessCanBus bus;
  hal::posix::InProcessCanBus::Node& master;
  hal::posix::InProcessCanBus::Node& sensor;
  TamperPort tamper;
  emu::SchunkNode node;
  hal::schunk::SchunkDriver driver;
  TimeUs t = 0;
};

}  // namespace visforce::test
