#pragma once
// Encoder faults (enc_glitch): the motor encoders of one joint read off by an offset for a
// short time (a miscount from electrical noise, a loose connector), injected in the world's
// encoder model (WorldState::q_motor), before the emulated HAL latches the ticks.

#include <cstdint>
#include <optional>
#include <string>

#include "core/types.hpp"
#include "faults/fault_spec.hpp"
#include "faults/fault_window.hpp"

namespace visforce::emu {

class EncoderFaultInjection {
 public:
  explicit EncoderFaultInjection(const FaultsSpec& faults);

  /// Edits the motor-side joint angles the encoders see at `t_us`; counts the physics steps
  /// it changed.
  void apply(TimeUs t_us, JointVec& q_motor, bool count);

  std::uint64_t injected(const std::string& kind) const;
  bool handles(const std::string& kind) const { return kind == "enc_glitch"; }

 private:
  struct Glitch {
    FaultWindow window;
    int joint = 0;  // 0-based
    double offset = 0.0;
    std::uint64_t injected = 0;
  };
  std::optional<Glitch> glitch_;
};

}  // namespace visforce::emu
