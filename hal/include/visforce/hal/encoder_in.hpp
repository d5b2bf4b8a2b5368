#pragma once
// EncoderIn: absolute joint encoders, raw ticks (the KUKA361 has 4096 ticks per motor revolution,
// hal/kuka361 turns ticks into joint angles).

#include <array>
#include <cstddef>
#include <cstdint>

#include "core/types.hpp"
#include "visforce/hal/hal_status.hpp"

namespace visforce::hal {

constexpr std::size_t kEncoderChannels = 6;

struct EncoderSample {
  std::array<std::int32_t, kEncoderChannels> ticks{};
  TimeUs stamp_us = 0;  ///< when the encoders were latched
};

class EncoderIn {
 public:
  /// Latches and reads all encoders. io_error when a channel failed (e.g. SSI frame error).
  virtual HalStatus read(EncoderSample& out) = 0;

 protected:
  ~EncoderIn() = default;
};

}  // namespace visforce::hal
