#include "core/butterworth.hpp"

#include <cmath>

#include "core/units.hpp"

namespace visforce {

namespace {
constexpr double kSqrt2 = 1.41421356237309504880;
}  // namespace

// Bilinear transform of Ωc²/(s² + √2·Ωc·s + Ωc²) with s = 2·fs·(z−1)/(z+1) and the prewarped
// Ωc = 2·fs·tan(π·fc/fs). With K = tan(π·fc/fs) the factors 2·fs cancel:
//   H(z) = K²(1 + 2z⁻¹ + z⁻²) / ((1 + √2K + K²) + 2(K² − 1)z⁻¹ + (1 − √2K + K²)z⁻²).
Result<BiquadCoefficients> butterworth_lowpass2(double fs_hz, double fc_hz) {
  if (!std::isfinite(fs_hz) || !std::isfinite(fc_hz) || fs_hz <= 0.0 || fc_hz <= 0.0 ||
      fc_hz >= 0.5 * fs_hz) {
    return Status::invalid_argument;
  }
  const double K = std::tan(kPi * fc_hz / fs_hz);
  const double K2 = K * K;
  const double norm = 1.0 / (1.0 + kSqrt2 * K + K2);
  BiquadCoefficients c;
  c.b0 = K2 * norm;
  c.b1 = 2.0 * c.b0;
  c.b2 = c.b0;
  c.a1 = 2.0 * (K2 - 1.0) * norm;
  c.a2 = (1.0 - kSqrt2 * K + K2) * norm;
  return c;
}

double dc_gain(const BiquadCoefficients& c) {
  return (c.b0 + c.b1 + c.b2) / (1.0 + c.a1 + c.a2);
}

double magnitude_response(const BiquadCoefficients& c, double f_hz, double fs_hz) {
  // H(e^{jω}) with z⁻¹ = cos ω − j sin ω, z⁻² = cos 2ω − j sin 2ω.
  const double w = 2.0 * kPi * f_hz / fs_hz;
  const double c1 = std::cos(w), s1 = std::sin(w);
  const double c2 = std::cos(2.0 * w), s2 = std::sin(2.0 * w);
  const double num_re = c.b0 + c.b1 * c1 + c.b2 * c2;
  const double num_im = -(c.b1 * s1 + c.b2 * s2);
  const double den_re = 1.0 + c.a1 * c1 + c.a2 * c2;
  const double den_im = -(c.a1 * s1 + c.a2 * s2);
  return std::sqrt((num_re * num_re + num_im * num_im) / (den_re * den_re + den_im * den_im));
}

}  // namespace visforce
