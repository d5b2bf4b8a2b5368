#pragma once
// The six drive references on two AD5754R quad ±10 V DACs on SPI1 of the STM32H743 (RM0433
// "Serial peripheral interface"), as a hal::AnalogOut. All six DAC registers are written with LDAC
// held high, then one LDAC pulse updates every output at once; clear() pulses CLR, which sets all
// outputs to 0 V asynchronously (the safe state, independent of the SPI).
//
// Wiring (the analogue daughter board; change the pins here): SPI1 SCK PA5, MISO PA6, MOSI PA7
// (AF5); SYNC of DAC 0 on PA4, of DAC 1 on PA3; LDAC (both) PA2; CLR (both) PA1. SPI kernel clock
// per_ck = HSI 64 MHz (SPI123SEL = 100) divided by 4: 16 MHz (the AD5754R takes 30 MHz), mode 1
// (CPOL 0, CPHA 1: the DAC samples on the falling edge), 24-bit frames, MSB first.

#include <cstdint>

#include "board/stm32h743/ad5754r.hpp"
#include "board/stm32h743/gpio.hpp"
#include "visforce/hal/analog_out.hpp"

namespace visforce::board::stm32h743 {

class Ad5754rAnalogOut final : public hal::AnalogOut {
 public:
  /// Clocks, pins, SPI; both DACs: ±10 V on every channel, outputs and reference powered up
  /// (DAC 1 C–D stay down), thermal shutdown and current clamp on, all outputs 0 V.
  hal::HalStatus init();
  hal::HalStatus write(const hal::AnalogVolts& volts) override;
  double max_abs_volts() const override { return ad5754r::kFullScaleVolts; }
  /// All outputs to 0 V now (CLR pulse).
  void clear();

 private:
  bool transfer(std::uint32_t dac, std::uint32_t word);
  bool started_ = false;
};

}  // namespace visforce::board::stm32h743
