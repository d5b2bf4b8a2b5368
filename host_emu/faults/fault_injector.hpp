#pragma once
// FaultInjector: the faults of one run (docs/emulator.md, "Fault injection"), each at the place
// where the real fault would occur: the virtual CAN bus, the SCHUNK sensor node's gauges, the
// camera and grabber, the encoder model. The World owns it (camera and encoders); the runner
// attaches the bus and the sensor node once they exist. Deterministic for a seed in lockstep.

#include <cstdint>
#include <string>

#include <nlohmann/json.hpp>

#include "faults/camera_faults.hpp"
#include "faults/can_faults.hpp"
#include "faults/encoder_faults.hpp"
#include "faults/fault_spec.hpp"
#include "faults/ft_faults.hpp"

namespace visforce::emu {

class FaultInjector {
 public:
  FaultInjector(const FaultsSpec& faults, std::uint64_t seed);

  /// The CAN faults on `bus` (bus-off hits the node called `firmware_node`), the gauge faults on
  /// the sensor node `sensor` (attached to the bus as `sensor_node`).
  void attach(hal::posix::InProcessCanBus& bus, const std::string& firmware_node, SchunkNode& sensor,
              const std::string& sensor_node);

  CameraFaultInjection& camera() { return camera_; }
  EncoderFaultInjection& encoders() { return encoders_; }

  /// What was injected, by kind.
  std::uint64_t injected(const std::string& kind) const;
  /// summary.json "faults": {kind: {injected, from_s, to_s (null: end of run), where}}.
  nlohmann::ordered_json summary() const;
  bool empty() const { return spec_.empty(); }

 private:
  FaultsSpec spec_;
  CanFaultInjection can_;
  FtFaultInjection ft_;
  CameraFaultInjection camera_;
  EncoderFaultInjection encoders_;
};

}  // namespace visforce::emu
