#pragma once
// DigitalIo: the drive enable and brake relays and the emergency-stop chain. Outputs are
// fail-safe: a de-energised output means drive disabled and brake applied, so a dead controller
// stops the robot. Bit i of a mask is axis i+1.

#include <cstdint>

#include "visforce/hal/hal_status.hpp"

namespace visforce::hal {

struct DigitalOutputs {
  std::uint8_t drive_enable_mask = 0;   ///< 1 = drive power stage enabled
  std::uint8_t brake_release_mask = 0;  ///< 1 = brake released (energised); 0 = brake applied
};

struct DigitalInputs {
  bool emergency_stop = false;        ///< true while the emergency-stop chain is open
  std::uint8_t drive_fault_mask = 0;  ///< 1 = the drive reports a fault
};

class DigitalIo {
 public:
  virtual HalStatus write_outputs(const DigitalOutputs& outputs) = 0;
  virtual HalStatus read_inputs(DigitalInputs& out) = 0;

 protected:
  ~DigitalIo() = default;
};

}  // namespace visforce::hal
