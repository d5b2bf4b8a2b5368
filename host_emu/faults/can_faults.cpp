#include "faults/can_faults.hpp"

#include <cmath>

#include "faults/fault_window.hpp"

namespace visforce::emu {

namespace {
bool is_can_kind(const std::string& k) {
  return k == "can_drop" || k == "can_burst" || k == "can_delay" || k == "can_corrupt" || k == "can_wrong_id" ||
         k == "can_busoff";
}
}  // namespace

CanFaultInjection::CanFaultInjection(const FaultsSpec& faults) {
  for (const FaultSpec& f : faults.faults) {
    if (is_can_kind(f.kind)) specs_.push_back(f);
  }
}

bool CanFaultInjection::handles(const std::string& kind) const { return is_can_kind(kind); }

void CanFaultInjection::attach(hal::posix::InProcessCanBus& bus, hal::posix::InProcessCanBus::Node& firmware,
                               const std::string& sensor_node, std::uint8_t sensor_base_id) {
  using K = hal::posix::CanFaultRule::Kind;
  bus_ = &bus;
  for (const FaultSpec& f : specs_) {
    const FaultWindow w = FaultWindow::of(f);
    if (f.kind == "can_busoff") {
      bus.schedule_bus_off(firmware, w.from_us, std::isfinite(f.to_s) ? w.to_us - w.from_us : 0);
      continue;
    }
    hal::posix::CanFaultRule r;
    r.from_us = w.from_us;
    r.to_us = w.to_us;
    if (f.kind == "can_drop") {
      r.kind = K::drop;
      r.rate = f.param("rate");
      r.max_count = static_cast<std::uint64_t>(f.param("count"));
    } else if (f.kind == "can_burst") {
      r.kind = K::burst;
      r.burst_frames = static_cast<std::uint32_t>(f.param("frames"));
      r.burst_period_us = static_cast<TimeUs>(std::llround(f.param("period_s") * 1e6));
    } else if (f.kind == "can_delay") {
      r.kind = K::delay;
      r.rate = f.param("rate");
      r.delay_us = static_cast<TimeUs>(std::llround(f.param("us")));
    } else if (f.kind == "can_corrupt") {
      r.kind = K::corrupt;
      r.rate = f.param("rate");
    } else if (f.kind == "can_wrong_id") {
      r.kind = K::wrong_id;
      r.rate = f.param("rate");
      const auto id = static_cast<std::uint32_t>(f.param("id"));
      r.wrong_id = id != 0 ? id : ((static_cast<std::uint32_t>(sensor_base_id) << 4) | 0xAu);
      r.sender = sensor_node;
    }
    rules_.emplace_back(f.kind, bus.add_fault_rule(r));
  }
}

std::uint64_t CanFaultInjection::injected(const std::string& kind) const {
  if (bus_ == nullptr) return 0;
  if (kind == "can_busoff") return bus_->bus_offs_injected();
  for (const auto& [k, index] : rules_) {
    if (k == kind) return bus_->fault_rule(index).injected;
  }
  return 0;
}

}  // namespace visforce::emu
