#include "board/stm32h743/ad5754r_analog_out.hpp"

#include <cmath>

#include "registers.hpp"

namespace visforce::board::stm32h743 {
namespace {

using cm7::reg;

constexpr std::uintptr_t kSpi1 = 0x40013000;
constexpr std::uintptr_t kCr1 = kSpi1 + 0x00;
constexpr std::uintptr_t kCr2 = kSpi1 + 0x04;
constexpr std::uintptr_t kCfg1 = kSpi1 + 0x08;
constexpr std::uintptr_t kCfg2 = kSpi1 + 0x0C;
constexpr std::uintptr_t kSr = kSpi1 + 0x14;
constexpr std::uintptr_t kIfcr = kSpi1 + 0x18;
constexpr std::uintptr_t kTxdr = kSpi1 + 0x20;
constexpr std::uintptr_t kRxdr = kSpi1 + 0x30;

constexpr std::uint32_t kCr1Spe = 1u << 0;
constexpr std::uint32_t kCr1Cstart = 1u << 9;
constexpr std::uint32_t kCr1Ssi = 1u << 12;
constexpr std::uint32_t kSrRxp = 1u << 0;
constexpr std::uint32_t kSrEot = 1u << 3;
constexpr std::uint32_t kIfcrEotc = 1u << 3;
constexpr std::uint32_t kIfcrTxtfc = 1u << 4;

constexpr Pin kSck{kGpioA, 5};
constexpr Pin kMiso{kGpioA, 6};
constexpr Pin kMosi{kGpioA, 7};
constexpr Pin kSync[2] = {{kGpioA, 4}, {kGpioA, 3}};
constexpr Pin kLdac{kGpioA, 2};
constexpr Pin kClr{kGpioA, 1};

void short_delay() {
  for (int i = 0; i < 16; ++i) __asm volatile("nop");
}

}  // namespace

bool Ad5754rAnalogOut::transfer(std::uint32_t dac, std::uint32_t word) {
  write_pin(kSync[dac], false);
  reg(kCr2) = 1u;  // TSIZE: one 24-bit frame
  reg(kCr1) = kCr1Ssi | kCr1Spe;
  reg(kTxdr) = word;
  reg(kCr1) = kCr1Ssi | kCr1Spe | kCr1Cstart;
  bool ok = false;
  for (std::uint32_t i = 0; i < 100'000u; ++i) {
    if ((reg(kSr) & kSrEot) != 0u) {
      ok = true;
      break;
    }
  }
  if ((reg(kSr) & kSrRxp) != 0u) {
    const std::uint32_t unused = reg(kRxdr);  // drain the receive FIFO; SDO readback is not used
    (void)unused;
  }
  reg(kIfcr) = kIfcrEotc | kIfcrTxtfc;
  reg(kCr1) = kCr1Ssi;  // SPE off between frames
  write_pin(kSync[dac], true);
  return ok;
}

hal::HalStatus Ad5754rAnalogOut::init() {
  // SPI1 kernel clock: per_ck (HSI after reset), SPI123SEL = 100.
  reg(kRccD2Ccip1r) = (reg(kRccD2Ccip1r) & ~(7u << 12)) | (4u << 12);
  reg(kRccApb2Enr) |= 1u << 12;
  cm7::dsb();
  configure_output(kSync[0], true);
  configure_output(kSync[1], true);
  configure_output(kLdac, true);
  configure_output(kClr, true);
  configure_af(kSck, 5);
  configure_af(kMiso, 5);
  configure_af(kMosi, 5);
  reg(kCr1) = kCr1Ssi;
  reg(kCfg1) = (0b001u << 28) | 23u;  // MBR /4, DSIZE 24 bits
  reg(kCfg2) = (1u << 31) | (1u << 26) | (1u << 24) | (1u << 22);  // AFCNTR, SSM, CPHA, MASTER
  using namespace ad5754r;
  constexpr std::uint32_t power[2] = {kPowerRef | 0xFu, kPowerRef | 0x3u};
  bool ok = true;
  for (std::uint32_t d = 0; d < 2; ++d) {
    ok = ok && transfer(d, write_word(Reg::control, kCtrlSettings, kSettingsClampTsd));
    ok = ok && transfer(d, write_word(Reg::range, kChannelAll, kRangeBipolar10V));
    ok = ok && transfer(d, write_word(Reg::power, 0, power[d]));
    ok = ok && transfer(d, write_word(Reg::dac, kChannelAll, code_for_volts(0.0)));
  }
  if (!ok) return hal::HalStatus::io_error;
  write_pin(kLdac, false);
  short_delay();
  write_pin(kLdac, true);
  started_ = true;
  return hal::HalStatus::ok;
}

hal::HalStatus Ad5754rAnalogOut::write(const hal::AnalogVolts& volts) {
  if (!started_) return hal::HalStatus::not_ready;
  for (double v : volts) {
    if (std::isnan(v)) return hal::HalStatus::invalid_argument;
  }
  bool ok = true;
  for (std::uint32_t axis = 0; axis < hal::kAnalogChannels; ++axis) {
    const std::uint32_t word = ad5754r::write_word(ad5754r::Reg::dac, ad5754r::channel_of_axis(axis),
                                                   ad5754r::code_for_volts(volts[axis]));
    ok = ok && transfer(ad5754r::dac_of_axis(axis), word);
  }
  if (!ok) {
    clear();
    return hal::HalStatus::io_error;
  }
  write_pin(kLdac, false);  // all six outputs change on this edge
  short_delay();
  write_pin(kLdac, true);
  return hal::HalStatus::ok;
}

void Ad5754rAnalogOut::clear() {
  write_pin(kClr, false);
  short_delay();
  write_pin(kClr, true);
}

}  // namespace visforce::board::stm32h743
