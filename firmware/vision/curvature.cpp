#include "vision/curvature.hpp"

#include <array>
#include <cmath>

#include "core/units.hpp"

namespace visforce::vision {

double wrap_angle(double a) {
  a = std::fmod(a + kPi, 2.0 * kPi);
  if (a <= 0.0) a += 2.0 * kPi;
  return a - kPi;
}

bool arc_lengths(std::span<const double> x, std::span<const double> y, std::span<double> s, double s0) {
  if (x.size() != y.size() || s.size() < x.size()) return false;
  for (std::size_t i = 0; i < x.size(); ++i) {
    s[i] = i == 0 ? s0 : s[i - 1] + std::hypot(x[i] - x[i - 1], y[i] - y[i - 1]);
  }
  return true;
}

Result<CurvatureEstimate, FitError> estimate_curvature(std::span<const double> s, std::span<const double> theta,
                                                       const CurvatureConfig& config) {
  if (s.size() != theta.size()) return FitError::size_mismatch;
  if (s.size() > static_cast<std::size_t>(kMaxCurvatureTangents)) return FitError::too_many_points;
  if (s.size() < 2) return FitError::too_few_points;
  std::array<double, kMaxCurvatureTangents> unwrapped{};
  unwrapped[0] = theta[0];
  for (std::size_t i = 1; i < theta.size(); ++i) {
    unwrapped[i] = unwrapped[i - 1] + wrap_angle(theta[i] - theta[i - 1]);
  }
  const std::span<const double> th(unwrapped.data(), theta.size());
  const auto fit = config.method == CurvatureMethod::least_squares
                       ? fit_first_order(s, th)  // (3.21)
                       : fit_first_order_tls(s, th, config.tls_angle_scale);  // (6.19)
  if (!fit) return fit.error();
  CurvatureEstimate e;
  e.kappa = fit->slope;
  double mean_s = 0.0;
  for (const double v : s) mean_s += v;
  mean_s /= static_cast<double>(s.size());
  e.mean_s = mean_s;
  e.theta_at_mean = fit->slope * mean_s + fit->intercept;
  e.rms_residual = fit->rms_residual;
  e.m = fit->n;
  return e;
}

}  // namespace visforce::vision
