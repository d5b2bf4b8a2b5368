#pragma once
// Arm CMSDK APB UART (Cortex-M System Design Kit TRM, "APB UART"), as on the MPS2 boards.

#include <cstdint>

namespace visforce::board::mps2 {

class CmsdkUart {
 public:
  explicit constexpr CmsdkUart(std::uintptr_t base) : base_(base) {}
  /// Enables the transmitter with a baud divisor (≥ 16; QEMU ignores the rate).
  void init(std::uint32_t pclk_hz, std::uint32_t baud) const;
  void write(char c) const;
  void write(const char* text) const;

 private:
  std::uintptr_t base_;
};

}  // namespace visforce::board::mps2
