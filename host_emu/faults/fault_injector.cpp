#include "faults/fault_injector.hpp"

#include <cmath>
#include <stdexcept>

namespace visforce::emu {

FaultInjector::FaultInjector(const FaultsSpec& faults, std::uint64_t seed)
    : spec_(faults), can_(faults), ft_(faults), camera_(faults, seed), encoders_(faults) {}

void FaultInjector::attach(hal::posix::InProcessCanBus& bus, const std::string& firmware_node, SchunkNode& sensor,
                           const std::string& sensor_node) {
  hal::posix::InProcessCanBus::Node* fw = bus.find_node(firmware_node);
  if (fw == nullptr) throw std::logic_error("FaultInjector: no CAN node '" + firmware_node + "'");
  can_.attach(bus, *fw, sensor_node, sensor.base_id());
  ft_.attach(sensor);
}

std::uint64_t FaultInjector::injected(const std::string& kind) const {
  if (can_.handles(kind)) return can_.injected(kind);
  if (ft_.handles(kind)) return ft_.injected(kind);
  if (camera_.handles(kind)) return camera_.injected(kind);
  if (encoders_.handles(kind)) return encoders_.injected(kind);
  return 0;
}

nlohmann::ordered_json FaultInjector::summary() const {
  nlohmann::ordered_json j = nlohmann::ordered_json::object();
  for (const FaultSpec& f : spec_.faults) {
    nlohmann::ordered_json e;
    e["injected"] = injected(f.kind);
    e["from_s"] = f.from_s;
    if (std::isfinite(f.to_s)) {
      e["to_s"] = f.to_s;
    } else {
      e["to_s"] = nullptr;
    }
    for (const auto& [name, value] : f.params) e[name] = value;
    const FaultKindInfo* info = find_fault_kind(f.kind);
    e["where"] = info != nullptr ? info->where : "";
    j[f.kind] = e;
  }
  return j;
}

}  // namespace visforce::emu
