// STM32H743 production board (RM0433). The core runs from the 64 MHz HSI that the chip starts on;
// the console is USART3 on PD8 (TX) / PD9 (RX), the ST-LINK virtual COM port of ST's H743 boards.
// Raising the clock to 400 MHz (PLL1, VOS1) is a board bring-up step documented in
// docs/porting.md; the run loop only needs cpu_hz() to be right.

#include <cstdint>

#include "board.hpp"
#include "registers.hpp"

namespace visforce::board {
namespace {

constexpr std::uint32_t kHsiHz = 64'000'000;

// RCC (RM0433 §8.7)
constexpr std::uintptr_t kRcc = 0x58024400;
constexpr std::uintptr_t kRccAhb4Enr = kRcc + 0x0E0;   // GPIODEN = bit 3
constexpr std::uintptr_t kRccApb1LEnr = kRcc + 0x0E8;  // USART3EN = bit 18
// GPIOD (RM0433 §11.4)
constexpr std::uintptr_t kGpioD = 0x58020C00;
constexpr std::uintptr_t kGpioModer = 0x00;
constexpr std::uintptr_t kGpioAfrh = 0x24;
// USART3 (RM0433 §48.8)
constexpr std::uintptr_t kUsart3 = 0x40004800;
constexpr std::uintptr_t kUsartCr1 = 0x00;
constexpr std::uintptr_t kUsartBrr = 0x0C;
constexpr std::uintptr_t kUsartIsr = 0x1C;
constexpr std::uintptr_t kUsartTdr = 0x28;
constexpr std::uint32_t kCr1Ue = 1u << 0;
constexpr std::uint32_t kCr1Te = 1u << 3;
constexpr std::uint32_t kIsrTxe = 1u << 7;

void usart3_put(char c) {
  while ((cm7::reg(kUsart3 + kUsartIsr) & kIsrTxe) == 0u) {
  }
  cm7::reg(kUsart3 + kUsartTdr) = static_cast<std::uint8_t>(c);
}

}  // namespace

const char* name() { return "STM32H743 (Cortex-M7, production board)"; }
std::uint32_t cpu_hz() { return kHsiHz; }

void init() {
  using cm7::reg;
  reg(kRccAhb4Enr) |= 1u << 3;    // GPIOD clock
  reg(kRccApb1LEnr) |= 1u << 18;  // USART3 clock (kernel clock: PCLK1 = HSI after reset)
  cm7::dsb();
  // PD8, PD9: alternate function 7 (USART3)
  reg(kGpioD + kGpioModer) = (reg(kGpioD + kGpioModer) & ~(0xFu << 16)) | (0xAu << 16);
  reg(kGpioD + kGpioAfrh) = (reg(kGpioD + kGpioAfrh) & ~0xFFu) | 0x77u;
  reg(kUsart3 + kUsartBrr) = kHsiHz / 115200u;
  reg(kUsart3 + kUsartCr1) = kCr1Ue | kCr1Te;
}

void console_write(const char* text) {
  for (; *text; ++text) {
    if (*text == '\n') usart3_put('\r');
    usart3_put(*text);
  }
}

// A production board runs until powered off; there is no host to ask for a cycle count.
std::uint32_t requested_control_cycles() { return 0; }

void finish(bool) {
  // Never reached with requested_control_cycles() == 0; stop safely if it ever is.
  cm7::disable_irq();
  for (;;) cm7::wfi();
}

}  // namespace visforce::board
