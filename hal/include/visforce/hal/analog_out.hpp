#pragma once
// AnalogOut: the drive reference voltages, one channel per robot axis. All channels are updated
// together (simultaneous update: the board's DACs load on one LDAC edge), so the six axes never
// see a half-written command.

#include <array>
#include <cstddef>

#include "visforce/hal/hal_status.hpp"

namespace visforce::hal {

constexpr std::size_t kAnalogChannels = 6;

using AnalogVolts = std::array<double, kAnalogChannels>;

class AnalogOut {
 public:
  /// Writes all channels (volts). Backends clamp to their range; invalid_argument for NaN.
  virtual HalStatus write(const AnalogVolts& volts) = 0;
  /// The voltage range of every channel (the KUKA361 drives take ±10 V).
  virtual double max_abs_volts() const = 0;

 protected:
  ~AnalogOut() = default;
};

}  // namespace visforce::hal
