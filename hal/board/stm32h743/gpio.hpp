#pragma once
// STM32H743 GPIO and RCC helpers for the board drivers (RM0433 §8 RCC, §11 GPIO).

#include <cstdint>

#include "registers.hpp"

namespace visforce::board::stm32h743 {

constexpr std::uintptr_t kRcc = 0x58024400;
constexpr std::uintptr_t kRccCr = kRcc + 0x000;        // HSEON bit 16, HSERDY bit 17
constexpr std::uintptr_t kRccD2Ccip1r = kRcc + 0x050;  // SPI123SEL 14:12, FDCANSEL 29:28
constexpr std::uintptr_t kRccAhb4Enr = kRcc + 0x0E0;   // GPIOxEN = bit x
constexpr std::uintptr_t kRccApb1HEnr = kRcc + 0x0EC;  // FDCANEN bit 8
constexpr std::uintptr_t kRccApb2Enr = kRcc + 0x0F0;   // SPI1EN bit 12

constexpr std::uintptr_t kGpioA = 0x58020000;
constexpr std::uintptr_t kGpioH = 0x58021C00;

struct Pin {
  std::uintptr_t port;
  std::uint32_t pin;
};

inline void enable_port_clock(Pin p) {
  cm7::reg(kRccAhb4Enr) |= 1u << ((p.port - kGpioA) / 0x400u);
  cm7::dsb();
}

/// Alternate function `af`, very high speed.
inline void configure_af(Pin p, std::uint32_t af) {
  enable_port_clock(p);
  auto& moder = cm7::reg(p.port + 0x00);
  moder = (moder & ~(3u << (2 * p.pin))) | (2u << (2 * p.pin));
  auto& speed = cm7::reg(p.port + 0x08);
  speed |= 3u << (2 * p.pin);
  auto& afr = cm7::reg(p.port + (p.pin < 8 ? 0x20 : 0x24));
  const std::uint32_t shift = 4u * (p.pin % 8u);
  afr = (afr & ~(0xFu << shift)) | (af << shift);
}

inline void write_pin(Pin p, bool high) { cm7::reg(p.port + 0x18) = high ? (1u << p.pin) : (1u << (p.pin + 16)); }

/// Push-pull output, driven to `high` before it becomes an output (no glitch).
inline void configure_output(Pin p, bool high) {
  enable_port_clock(p);
  write_pin(p, high);
  auto& moder = cm7::reg(p.port + 0x00);
  moder = (moder & ~(3u << (2 * p.pin))) | (1u << (2 * p.pin));
  cm7::reg(p.port + 0x08) |= 2u << (2 * p.pin);  // high speed
}

}  // namespace visforce::board::stm32h743
