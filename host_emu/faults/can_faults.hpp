#pragma once
// CAN faults (can_drop, can_burst, can_delay, can_corrupt, can_wrong_id, can_busoff) become
// rules and a scheduled bus-off of the in-process bus (hal/posix/inproc_can_bus.hpp): they act
// on frames on the wire, where a real bus fault would, seeded by the bus.

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "faults/fault_spec.hpp"
#include "hal/posix/inproc_can_bus.hpp"

namespace visforce::emu {

class CanFaultInjection {
 public:
  explicit CanFaultInjection(const FaultsSpec& faults);

  /// Installs the faults on `bus`; bus-off hits `firmware` (the firmware's controller). Replies
  /// on a wrong id are sent by the node called `sensor_node`, whose protocol base id is
  /// `sensor_base_id`.
  void attach(hal::posix::InProcessCanBus& bus, hal::posix::InProcessCanBus::Node& firmware,
              const std::string& sensor_node, std::uint8_t sensor_base_id);

  /// Frames (bus-offs for can_busoff) injected so far by `kind`; 0 for a kind not configured.
  std::uint64_t injected(const std::string& kind) const;
  bool handles(const std::string& kind) const;

 private:
  std::vector<FaultSpec> specs_;
  hal::posix::InProcessCanBus* bus_ = nullptr;
  std::vector<std::pair<std::string, std::size_t>> rules_;  // kind → rule index
};

}  // namespace visforce::emu
