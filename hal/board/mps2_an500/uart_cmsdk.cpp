#include "uart_cmsdk.hpp"

#include "registers.hpp"

namespace visforce::board::mps2 {
namespace {
constexpr std::uintptr_t kData = 0x000;
constexpr std::uintptr_t kState = 0x004;
constexpr std::uintptr_t kCtrl = 0x008;
constexpr std::uintptr_t kBaudDiv = 0x010;
constexpr std::uint32_t kStateTxFull = 1u << 0;
constexpr std::uint32_t kCtrlTxEnable = 1u << 0;
}  // namespace

void CmsdkUart::init(std::uint32_t pclk_hz, std::uint32_t baud) const {
  std::uint32_t div = pclk_hz / baud;
  if (div < 16u) div = 16u;
  cm7::reg(base_ + kBaudDiv) = div;
  cm7::reg(base_ + kCtrl) = kCtrlTxEnable;
}

void CmsdkUart::write(char c) const {
  while ((cm7::reg(base_ + kState) & kStateTxFull) != 0u) {
  }
  cm7::reg(base_ + kData) = static_cast<std::uint8_t>(c);
}

void CmsdkUart::write(const char* text) const {
  while (*text) {
    if (*text == '\n') write('\r');
    write(*text++);
  }
}

}  // namespace visforce::board::mps2
