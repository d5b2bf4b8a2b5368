#include "core/least_squares.hpp"

#include <cmath>

namespace visforce {

const char* to_string(FitError e) {
  switch (e) {
    case FitError::none: return "none";
    case FitError::too_few_points: return "too_few_points";
    case FitError::too_many_points: return "too_many_points";
    case FitError::size_mismatch: return "size_mismatch";
    case FitError::not_finite: return "not_finite";
    case FitError::degenerate: return "degenerate";
    case FitError::ill_conditioned: return "ill_conditioned";
  }
  return "unknown";
}

namespace {

struct Moments {
  double mean_x = 0.0, mean_y = 0.0;
  double sxx = 0.0, syy = 0.0, sxy = 0.0;  // centred sums of squares and products
  int n = 0;
};

FitError check_inputs(std::span<const double> x, std::span<const double> y, std::size_t min_points) {
  if (x.size() != y.size()) return FitError::size_mismatch;
  if (x.size() < min_points) return FitError::too_few_points;
  if (x.size() > static_cast<std::size_t>(kMaxFitPoints)) return FitError::too_many_points;
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (!std::isfinite(x[i]) || !std::isfinite(y[i])) return FitError::not_finite;
  }
  return FitError::none;
}

// Two passes (mean, then centred sums) keep the sums accurate for image coordinates.
Moments moments(std::span<const double> x, std::span<const double> y) {
  Moments m;
  m.n = static_cast<int>(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) {
    m.mean_x += x[i];
    m.mean_y += y[i];
  }
  m.mean_x /= m.n;
  m.mean_y /= m.n;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double dx = x[i] - m.mean_x, dy = y[i] - m.mean_y;
    m.sxx += dx * dx;
    m.syy += dy * dy;
    m.sxy += dx * dy;
  }
  return m;
}

// Residual statistics of x = a·y + b: RMS of the x residuals (OLS) or of the normal distances
// (TLS), and the largest normal distance.
void residuals(std::span<const double> x, std::span<const double> y, bool normal, LineFit& fit) {
  const double norm = std::sqrt(1.0 + fit.a * fit.a);
  double ss = 0.0, worst = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double r = x[i] - (fit.a * y[i] + fit.b);
    const double d = std::fabs(r) / norm;
    ss += normal ? d * d : r * r;
    worst = d > worst ? d : worst;
  }
  fit.rms_residual = std::sqrt(ss / static_cast<double>(x.size()));
  fit.max_residual = worst;
}

}  // namespace

Result<LineFit, FitError> fit_line_ols(std::span<const double> x, std::span<const double> y,
                                       const LineFitOptions& options) {
  if (const FitError e = check_inputs(x, y, 2); e != FitError::none) return e;
  const Moments m = moments(x, y);
  if (!(m.syy > 0.0)) return FitError::degenerate;
  if (m.syy < options.min_y_spread_ratio * options.min_y_spread_ratio * m.sxx) {
    return FitError::ill_conditioned;
  }
  LineFit fit;
  fit.a = m.sxy / m.syy;  // (3.19) normal equations, centred
  fit.b = m.mean_x - fit.a * m.mean_y;
  fit.mean_x = m.mean_x;
  fit.mean_y = m.mean_y;
  fit.n = m.n;
  residuals(x, y, false, fit);
  return fit;
}

namespace {

// (6.9) by TLS from centred moments: the line runs along the eigenvector of the larger
// eigenvalue of the 2x2 scatter matrix; x = a·y + b needs that direction away from the x axis.
Result<LineFit, FitError> tls_from_moments(const Moments& m, const LineFitOptions& options) {
  const double trace = m.sxx + m.syy;
  if (!(trace > 0.0)) return FitError::degenerate;
  const double root = std::hypot(0.5 * (m.sxx - m.syy), m.sxy);
  if (!(root > 1e-12 * trace)) return FitError::degenerate;  // isotropic cloud: no direction
  const double lambda_min = 0.5 * trace - root;
  const double phi = 0.5 * std::atan2(2.0 * m.sxy, m.sxx - m.syy);
  const double dx = std::cos(phi), dy = std::sin(phi);
  if (std::fabs(dy) < options.min_y_spread_ratio) return FitError::ill_conditioned;
  LineFit fit;
  fit.a = dx / dy;
  fit.b = m.mean_x - fit.a * m.mean_y;
  fit.mean_x = m.mean_x;
  fit.mean_y = m.mean_y;
  fit.n = m.n;
  fit.rms_residual = std::sqrt((lambda_min > 0.0 ? lambda_min : 0.0) / m.n);
  return fit;
}

}  // namespace

Result<LineFit, FitError> fit_line_tls(std::span<const double> x, std::span<const double> y,
                                       const LineFitOptions& options) {
  if (const FitError e = check_inputs(x, y, 2); e != FitError::none) return e;
  auto fit = tls_from_moments(moments(x, y), options);
  if (!fit) return fit;
  const double rms = fit->rms_residual;
  residuals(x, y, true, fit.value());
  fit.value().rms_residual = rms;
  return fit;
}

double contour_angle(const LineFit& fit) { return -std::atan(fit.a); }  // a = tan(-θ) (6.9)

Result<FirstOrderFit, FitError> fit_first_order(std::span<const double> u, std::span<const double> v) {
  if (const FitError e = check_inputs(u, v, 2); e != FitError::none) return e;
  // Same algebra as the line fit with the roles named (v = slope·u + c).
  const Moments m = moments(v, u);  // x := v, y := u
  if (!(m.syy > 0.0)) return FitError::degenerate;
  FirstOrderFit fit;
  fit.slope = m.sxy / m.syy;  // (3.21)
  fit.intercept = m.mean_x - fit.slope * m.mean_y;
  fit.n = m.n;
  double ss = 0.0;
  for (std::size_t i = 0; i < u.size(); ++i) {
    const double r = v[i] - (fit.slope * u[i] + fit.intercept);
    ss += r * r;
  }
  fit.rms_residual = std::sqrt(ss / m.n);
  return fit;
}

Result<FirstOrderFit, FitError> fit_first_order_tls(std::span<const double> u, std::span<const double> v,
                                                    double v_scale) {
  if (!(v_scale > 0.0) || !std::isfinite(v_scale)) return FitError::not_finite;
  if (const FitError e = check_inputs(u, v, 2); e != FitError::none) return e;
  Moments m = moments(v, u);  // x := v, y := u, then scale v
  m.mean_x *= v_scale;
  m.sxx *= v_scale * v_scale;
  m.sxy *= v_scale;
  LineFitOptions options;
  options.min_y_spread_ratio = 1e-9;
  const auto line = tls_from_moments(m, options);  // orthogonal fit of (3.21), as (6.19) asks
  if (!line) return line.error();
  FirstOrderFit fit;
  fit.slope = line->a / v_scale;
  fit.intercept = line->b / v_scale;
  fit.n = line->n;
  fit.rms_residual = line->rms_residual / v_scale;
  return fit;
}

}  // namespace visforce
