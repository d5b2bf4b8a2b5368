#include "board/stm32h743/ad5754r.hpp"

#include <cmath>

namespace visforce::board::stm32h743::ad5754r {

std::uint16_t code_for_volts(double volts, Coding coding) {
  if (std::isnan(volts)) volts = 0.0;
  // Offset binary: D = (V + 10) / 20 · 65536, in 0..65535.
  double d = std::round((volts + kFullScaleVolts) * (65536.0 / (2.0 * kFullScaleVolts)));
  if (d < 0.0) d = 0.0;
  if (d > 65535.0) d = 65535.0;
  const auto offset_binary = static_cast<std::uint16_t>(d);
  return coding == Coding::offset_binary ? offset_binary : static_cast<std::uint16_t>(offset_binary ^ 0x8000u);
}

double volts_for_code(std::uint16_t code, Coding coding) {
  const std::uint16_t d = coding == Coding::offset_binary ? code : static_cast<std::uint16_t>(code ^ 0x8000u);
  return static_cast<double>(d) * (2.0 * kFullScaleVolts / 65536.0) - kFullScaleVolts;
}

}  // namespace visforce::board::stm32h743::ad5754r
