#pragma once
// Pure parts of the AD5754R driver (Analog Devices AD5724R/AD5734R/AD5754R data sheet): the
// 24-bit input shift register words and the DAC code for a voltage. Two AD5754R quad ±10 V DACs
// give the six drive references: DAC 0 channels A–D = axes 1–4, DAC 1 channels A–B = axes 5–6
// (DAC 1 C–D powered down).
//
// Input shift register, MSB first:  R/W̄ | 0 | REG2..0 | A2..0 | D15..0
//   REG 000 DAC register (A = channel 0..3, 4 = all)
//   REG 001 output range select (D2..0: 100 = ±10 V)
//   REG 010 power control (D0..3 power up A..D, D4 internal 2.5 V reference)
//   REG 011 control: A 000 nop, 001 settings (D3 TSD, D2 clamp, D1 CLR select, D0 SDO off),
//                    100 clear, 101 load
// Bipolar ±10 V: V = 20 V · D / 65536 − 10 V (offset binary D), 305.18 µV per LSB. The BIN/2sCOMP
// pin of the board straps the coding; the board is built for two's complement (code 0 = 0 V, so a
// clear or a zeroed register is 0 V), and kCoding must match that strap.

#include <cstdint>

namespace visforce::board::stm32h743::ad5754r {

enum class Reg : std::uint32_t { dac = 0b000, range = 0b001, power = 0b010, control = 0b011 };
enum class Coding : std::uint8_t { offset_binary, twos_complement };
constexpr Coding kCoding = Coding::twos_complement;

constexpr std::uint32_t kChannelAll = 4;
constexpr std::uint32_t kRangeBipolar10V = 0b100;
constexpr std::uint32_t kCtrlSettings = 0b001;
constexpr std::uint32_t kCtrlClear = 0b100;
constexpr std::uint32_t kCtrlLoad = 0b101;
constexpr std::uint32_t kPowerRef = 1u << 4;
constexpr std::uint32_t kSettingsClampTsd = (1u << 3) | (1u << 2);  ///< thermal shutdown, current clamp; CLR to 0 V
constexpr double kFullScaleVolts = 10.0;

/// A write frame (bit 23 = 0).
constexpr std::uint32_t write_word(Reg reg, std::uint32_t address, std::uint32_t data) {
  return (static_cast<std::uint32_t>(reg) << 19) | ((address & 0x7u) << 16) | (data & 0xFFFFu);
}

/// DAC register data for `volts` in the ±10 V range (clamped to the range; NaN gives 0 V).
std::uint16_t code_for_volts(double volts, Coding coding = kCoding);
/// The voltage a code produces (inverse of code_for_volts up to ½ LSB).
double volts_for_code(std::uint16_t code, Coding coding = kCoding);

/// Axis (0..5) → which DAC (0, 1) and channel (0..3).
constexpr std::uint32_t dac_of_axis(std::uint32_t axis) { return axis < 4u ? 0u : 1u; }
constexpr std::uint32_t channel_of_axis(std::uint32_t axis) { return axis < 4u ? axis : axis - 4u; }

}  // namespace visforce::board::stm32h743::ad5754r
