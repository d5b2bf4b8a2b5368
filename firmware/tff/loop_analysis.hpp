#pragma once
// Analysis of the one-dimensional discrete control loops of §3.3 (Fig. 3.13 vision, Fig. 3.15
// force): the robot is an integrator behind a zero-order hold, R(z) = T/(z − 1) (eq. 3.9), in the
// forward path; the feedback path holds the sensor: a pure delay z^-d (eq. 3.10) for vision, a
// delay and a 2nd-order Butterworth low-pass for force. The loop output is the robot position
// (vision) or the contact force k·x (force; K^f·k_inv·k = K^f, compliance matched), i.e. the
// signal before the feedback path.
//
// Fixed-size polynomial arithmetic and an Aberth–Ehrlich root finder; no allocation. Used by
// `visforce loop` and the task checker's stability warnings, and usable on the target.

#include <complex>
#include <cstdint>

#include "core/status.hpp"

namespace visforce::tff {

inline constexpr int kMaxLoopDelay = 16;                  ///< samples of delay
inline constexpr int kMaxLoopOrder = kMaxLoopDelay + 3;   ///< degree of the characteristic eq.

/// Real polynomial in z, ascending powers: c[0] + c[1] z + ... + c[degree] z^degree.
struct Polynomial {
  int degree = 0;
  double c[kMaxLoopOrder + 1] = {};

  double eval(double z) const;
  std::complex<double> eval(std::complex<double> z) const;
};
Polynomial poly_mul(const Polynomial& a, const Polynomial& b);       ///< degrees must fit
Polynomial poly_axpy(double k, const Polynomial& a, const Polynomial& b);  ///< k·a + b

/// Roots of p (degree >= 1, leading coefficient non-zero) into `roots`; returns their number,
/// or -1 when the iteration did not converge. Sorted by decreasing magnitude.
int polynomial_roots(const Polynomial& p, std::complex<double>* roots);

/// Open loop K·G(z)·H(z) with forward G = ng/dg and feedback H = nh/dh; output y = G·e.
struct LoopModel {
  double sample_period_s = 0.0;
  Polynomial ng, dg, nh, dh;
};

struct VisionLoopParams {
  double gain = 1.0;       ///< K^vs (1/s)
  double rate_hz = 25.0;   ///< video rate (T^vs = 40 ms)
  int delay_samples = 2;   ///< z^-2 of eq. 3.10
};

struct ForceLoopParams {
  double gain = 1.0;        ///< K^f (1/s)
  double rate_hz = 100.0;   ///< T^f = 10 ms
  double cutoff_hz = 2.5;   ///< Butterworth cut-off
  int delay_samples = 1;    ///< the unit delay of Fig. 3.15
};

enum class LoopError : std::uint8_t {
  ok = 0,
  invalid_argument,  ///< rate, gain, cut-off or delay outside its domain
  no_convergence,    ///< the root finder did not converge
};
const char* to_string(LoopError e);

struct LoopAnalysis {
  double gain = 0.0;
  double sample_period_s = 0.0;
  bool stable = false;
  double marginal_gain = 0.0;  ///< smallest gain with a closed-loop pole on the unit circle
  double gain_margin = 0.0;    ///< marginal_gain / gain
  double critical_gain = 0.0;  ///< gain at which the dominant pole turns complex (NaN: never)
  double overshoot_pct = 0.0;  ///< of the unit step response of y (inf when unstable)
  double bandwidth_hz = 0.0;   ///< −3 dB frequency of y/r (NaN when unstable)
  double dominant_damping = 0.0;  ///< ζ of the dominant pole (s = ln z / T)
  int pole_count = 0;
  std::complex<double> poles[kMaxLoopOrder] = {};  ///< by decreasing magnitude
};

/// (3.9), (3.10)
Result<LoopModel, LoopError> vision_loop_model(const VisionLoopParams& p);
/// (3.9) with the filter and delay of Fig. 3.15 in the feedback path
Result<LoopModel, LoopError> force_loop_model(const ForceLoopParams& p);

/// Closed-loop characteristic polynomial dg·dh + K·ng·nh.
Polynomial characteristic(const LoopModel& m, double gain);
/// Smallest gain > 0 at which the loop becomes unstable (found by doubling from 1e-6 and
/// bisection; assumes the loop is stable for small gains); +inf if stable up to 1e9.
Result<double, LoopError> marginal_gain(const LoopModel& m);
Result<LoopAnalysis, LoopError> analyse_loop(const LoopModel& m, double gain);
Result<LoopAnalysis, LoopError> analyse_vision_loop(const VisionLoopParams& p);
Result<LoopAnalysis, LoopError> analyse_force_loop(const ForceLoopParams& p);

}  // namespace visforce::tff
