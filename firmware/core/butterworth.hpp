#pragma once
// Second-order Butterworth low-pass filters for the force loop (book §3.4, Fig. 3.18: fc = 10, 5
// or 2.5 Hz at fs = 100 Hz).
//
// The analogue prototype H(s) = Ωc² / (s² + √2·Ωc·s + Ωc²) is discretised with the bilinear
// transform s = 2·fs·(z − 1)/(z + 1), prewarped so that the digital filter is exactly −3 dB at
// fc. The filters run in direct form II transposed (two state words per channel) and never
// allocate. reset_to(y) puts a filter into the steady state of a constant input y, so that the
// output continues from y without a jump ("bumpless" start or re-tune).

#include "core/status.hpp"
#include "core/types.hpp"

namespace visforce {

/// Coefficients of H(z) = (b0 + b1 z⁻¹ + b2 z⁻²) / (1 + a1 z⁻¹ + a2 z⁻²); a0 = 1.
struct BiquadCoefficients {
  double b0 = 1.0;
  double b1 = 0.0;
  double b2 = 0.0;
  double a1 = 0.0;
  double a2 = 0.0;
};

/// 2nd-order Butterworth low-pass for sample rate fs_hz and −3 dB frequency fc_hz, by the
/// prewarped bilinear transform. Status::invalid_argument unless fs_hz > 0 and
/// 0 < fc_hz < fs_hz / 2 (all finite).
Result<BiquadCoefficients> butterworth_lowpass2(double fs_hz, double fc_hz);

/// Gain at DC, H(1) = (b0 + b1 + b2) / (1 + a1 + a2).
double dc_gain(const BiquadCoefficients& c);

/// |H(e^{jω})| at frequency f_hz for sample rate fs_hz.
double magnitude_response(const BiquadCoefficients& c, double f_hz, double fs_hz);

/// One channel, direct form II transposed.
class Biquad {
 public:
  Biquad() = default;
  explicit Biquad(const BiquadCoefficients& c) : c_(c) {}

  /// Filters one sample and returns the output.
  double step(double x) {
    const double y = c_.b0 * x + s1_;
    s1_ = c_.b1 * x - c_.a1 * y + s2_;
    s2_ = c_.b2 * x - c_.a2 * y;
    y_ = y;
    return y;
  }

  /// Steady state of a constant input `value`: the outputs are dc_gain·value (= value for a
  /// low-pass) for as long as the input stays at `value`.
  void reset_to(double value) {
    s2_ = (c_.b2 - c_.a2 * dc_gain_) * value;
    s1_ = (c_.b1 - c_.a1 * dc_gain_) * value + s2_;
    y_ = dc_gain_ * value;
  }

  /// New coefficients, state re-initialised to the last output (no jump in the output).
  void retune(const BiquadCoefficients& c) {
    set_coefficients(c);
    reset_to(dc_gain_ != 0.0 ? y_ / dc_gain_ : y_);
  }

  /// New coefficients, state kept as it is (the output may jump).
  void set_coefficients(const BiquadCoefficients& c) {
    c_ = c;
    dc_gain_ = dc_gain(c);
  }

  const BiquadCoefficients& coefficients() const { return c_; }
  /// Last output (or the value of the last reset_to()).
  double output() const { return y_; }

 private:
  BiquadCoefficients c_{};
  double dc_gain_ = 1.0;
  double s1_ = 0.0;
  double s2_ = 0.0;
  double y_ = 0.0;
};

/// N channels sharing one set of coefficients (a wrench: N = 6), direct form II transposed.
template <int N>
class BiquadBank {
 public:
  using Vector = Eigen::Matrix<double, N, 1>;

  BiquadBank() = default;
  explicit BiquadBank(const BiquadCoefficients& c) { set_coefficients(c); }

  /// Filters one sample of every channel and returns the outputs.
  const Vector& step(const Vector& x) {
    y_ = c_.b0 * x + s1_;
    s1_ = c_.b1 * x - c_.a1 * y_ + s2_;
    s2_ = c_.b2 * x - c_.a2 * y_;
    return y_;
  }

  /// Steady state of the constant input `value` on every channel (see Biquad::reset_to).
  void reset_to(const Vector& value) {
    s2_ = (c_.b2 - c_.a2 * dc_gain_) * value;
    s1_ = (c_.b1 - c_.a1 * dc_gain_) * value + s2_;
    y_ = dc_gain_ * value;
  }

  /// New coefficients, state re-initialised to the last output (no jump in the output).
  void retune(const BiquadCoefficients& c) {
    set_coefficients(c);
    const Vector input = dc_gain_ != 0.0 ? Vector(y_ / dc_gain_) : y_;
    reset_to(input);
  }

  /// New coefficients, state kept as it is (the output may jump).
  void set_coefficients(const BiquadCoefficients& c) {
    c_ = c;
    dc_gain_ = dc_gain(c);
  }

  const BiquadCoefficients& coefficients() const { return c_; }
  const Vector& output() const { return y_; }

 private:
  BiquadCoefficients c_{};
  double dc_gain_ = 1.0;
  Vector s1_ = Vector::Zero();
  Vector s2_ = Vector::Zero();
  Vector y_ = Vector::Zero();
};

/// Per-axis filter of a wrench [F; M].
using WrenchFilter = BiquadBank<6>;

}  // namespace visforce
