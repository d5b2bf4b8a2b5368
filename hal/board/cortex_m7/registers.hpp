#pragma once
// Cortex-M7 core registers used by the board layer (ARMv7-M Architecture Reference Manual,
// B3.2 System Control Space). Only what the run loop and start-up need.

#include <cstdint>

namespace visforce::board::cm7 {

inline volatile std::uint32_t& reg(std::uintptr_t address) {
  return *reinterpret_cast<volatile std::uint32_t*>(address);
}

// System control block
constexpr std::uintptr_t kScbIcsr = 0xE000ED04;   // interrupt control and state
constexpr std::uintptr_t kScbVtor = 0xE000ED08;   // vector table offset
constexpr std::uintptr_t kScbShpr3 = 0xE000ED20;  // priorities of PendSV (bits 23:16), SysTick (31:24)
constexpr std::uintptr_t kScbCpacr = 0xE000ED88;  // coprocessor access (FPU = CP10, CP11)
constexpr std::uint32_t kIcsrPendSvSet = 1u << 28;

// SysTick
constexpr std::uintptr_t kSysTickCtrl = 0xE000E010;
constexpr std::uintptr_t kSysTickLoad = 0xE000E014;
constexpr std::uintptr_t kSysTickVal = 0xE000E018;
constexpr std::uint32_t kSysTickEnable = 1u << 0;
constexpr std::uint32_t kSysTickTickInt = 1u << 1;
constexpr std::uint32_t kSysTickClkSourceCpu = 1u << 2;
constexpr std::uint32_t kSysTickCountFlag = 1u << 16;

inline void dsb() { __asm volatile("dsb 0xF" ::: "memory"); }
inline void isb() { __asm volatile("isb 0xF" ::: "memory"); }
inline void wfi() { __asm volatile("wfi"); }
inline void disable_irq() { __asm volatile("cpsid i" ::: "memory"); }
inline void enable_irq() { __asm volatile("cpsie i" ::: "memory"); }

}  // namespace visforce::board::cm7
