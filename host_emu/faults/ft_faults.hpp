#pragma once
// F/T sensor faults (ft_saturate, ft_drift, ft_stuck), injected in the SCHUNK sensor node's
// strain gauges (sensors/schunk_node.hpp), where the real faults happen: an overload drives a
// gauge to its ADC rail, a thermal drift shifts the gauges' bias, a broken gauge or amplifier
// freezes one channel. The firmware sees them only through the protocol.

#include <array>
#include <cstdint>
#include <optional>
#include <string>

#include "faults/fault_spec.hpp"
#include "faults/fault_window.hpp"
#include "sensors/schunk_node.hpp"

namespace visforce::emu {

class FtFaultInjection {
 public:
  explicit FtFaultInjection(const FaultsSpec& faults);

  /// Installs the gauge hook on `node` (nothing when no F/T fault is configured).
  void attach(SchunkNode& node);
  /// The hook: edits the gauge counts of a reply sent at `now`.
  void apply(TimeUs now, std::array<double, 6>& gauges);

  /// Gauge replies affected so far by `kind`.
  std::uint64_t injected(const std::string& kind) const;
  bool handles(const std::string& kind) const;
  bool any() const { return saturate_ || drift_ || stuck_; }

 private:
  struct Gauge {
    FaultWindow window;
    std::size_t gauge = 0;
    std::uint64_t injected = 0;
  };
  struct Drift {
    FaultWindow window;
    double rate = 0.0;
    int axis = 2;
    std::uint64_t injected = 0;
  };
  SchunkNode* node_ = nullptr;
  std::optional<Gauge> saturate_, stuck_;
  std::optional<Drift> drift_;
  std::optional<double> stuck_value_;
};

}  // namespace visforce::emu
