#pragma once
// Small least-squares solvers for the vision partition and its tools: the contour line
// x = a·y + b by ordinary LS and by total (orthogonal) LS (6.9), the first-order fit
// θ = κ·s + c of the curvature estimate (3.21), and a fixed-size normal-equation solver for
// polynomial models. Nothing allocates; the point count n is any value up to the documented
// capacity, and ill-conditioned problems return a status instead of a number.

#include <array>
#include <cmath>
#include <cstdint>
#include <span>

#include "core/status.hpp"
#include "core/types.hpp"

namespace visforce {

/// Largest number of points any fit here accepts (a 512-line image scanned on every line).
inline constexpr int kMaxFitPoints = 1024;

/// Why a fit failed.
enum class FitError : std::uint8_t {
  none = 0,
  too_few_points,     ///< fewer than the model needs (2 for a line)
  too_many_points,    ///< more than kMaxFitPoints
  size_mismatch,      ///< the coordinate spans differ in length
  not_finite,         ///< an input is NaN or infinite
  degenerate,         ///< the points do not determine the model (all y equal, all points equal)
  ill_conditioned,    ///< the model exists but is badly determined in this parameterisation
};

const char* to_string(FitError e);

/// A line x = a·y + b (the contour model (3.19) with the image's x as a function of y).
struct LineFit {
  double a = 0.0;             ///< slope dx/dy = tan(-θ) of (6.9)
  double b = 0.0;             ///< x at y = 0: the contour offset ^c x_p of (6.9)
  double rms_residual = 0.0;  ///< RMS of the residuals the method minimises (x for OLS, normal for TLS)
  double max_residual = 0.0;  ///< largest absolute distance of a point from the line, normal to it
  double mean_x = 0.0;        ///< centroid of the points
  double mean_y = 0.0;
  int n = 0;                  ///< points used
};

/// Tuning shared by the line fits.
struct LineFitOptions {
  /// A fit is ill-conditioned when the spread of y (its RMS about the mean) is below this
  /// fraction of the spread of x: the points run (nearly) along x and x = a·y + b is the
  /// wrong parameterisation.
  double min_y_spread_ratio = 1e-3;
};

/// Ordinary least squares of x = a·y + b: only x carries errors. (3.19), LS form of (6.9)
Result<LineFit, FitError> fit_line_ols(std::span<const double> x, std::span<const double> y,
                                       const LineFitOptions& options = {});

/// Total least squares of x = a·y + b: the line minimising the sum of squared normal
/// distances (both coordinates carry errors); closed form of the smallest singular vector of
/// the centred two-column data [x - x̄, y - ȳ]. (6.9)
Result<LineFit, FitError> fit_line_tls(std::span<const double> x, std::span<const double> y,
                                       const LineFitOptions& options = {});

/// Contour angle θ of a fitted line in the convention of (6.9): a = tan(-θ), θ in (-π/2, π/2).
double contour_angle(const LineFit& fit);

/// A first-order model v = slope·u + intercept.
struct FirstOrderFit {
  double slope = 0.0;
  double intercept = 0.0;
  double rms_residual = 0.0;
  int n = 0;
};

/// Ordinary least squares of v = slope·u + intercept; with u = s (arc length) and v = θ this is
/// the curvature fit θ(i) = κ·s(i) + c. (3.21)
Result<FirstOrderFit, FitError> fit_first_order(std::span<const double> u, std::span<const double> v);

/// Total least squares of the same model (as (6.19) suggests); the result depends on the
/// relative scaling of u and v, so `v_scale` multiplies v before the orthogonal fit (the slope
/// is scaled back). (3.21), (6.19)
Result<FirstOrderFit, FitError> fit_first_order_tls(std::span<const double> u, std::span<const double> v,
                                                    double v_scale = 1.0);

/// Solves the symmetric positive (semi)definite system A·x = b of size K by Cholesky with
/// pivot checks; `ill_conditioned` when a pivot falls below rel_tol times the largest
/// diagonal entry. Used by the normal equations of polynomial and calibration fits.
template <int K>
Result<Eigen::Matrix<double, K, 1>, FitError> solve_spd(const Eigen::Matrix<double, K, K>& A,
                                                         const Eigen::Matrix<double, K, 1>& b,
                                                         double rel_tol = 1e-12) {
  using Vec = Eigen::Matrix<double, K, 1>;
  double max_diag = 0.0;
  for (int i = 0; i < K; ++i) max_diag = A(i, i) > max_diag ? A(i, i) : max_diag;
  if (!(max_diag > 0.0)) return FitError::degenerate;
  Eigen::Matrix<double, K, K> L = Eigen::Matrix<double, K, K>::Zero();
  for (int j = 0; j < K; ++j) {
    double d = A(j, j);
    for (int k = 0; k < j; ++k) d -= L(j, k) * L(j, k);
    if (!(d > rel_tol * max_diag)) return FitError::ill_conditioned;
    const double ljj = std::sqrt(d);
    L(j, j) = ljj;
    for (int i = j + 1; i < K; ++i) {
      double s = A(i, j);
      for (int k = 0; k < j; ++k) s -= L(i, k) * L(j, k);
      L(i, j) = s / ljj;
    }
  }
  Vec z;
  for (int i = 0; i < K; ++i) {
    double s = b(i);
    for (int k = 0; k < i; ++k) s -= L(i, k) * z(k);
    z(i) = s / L(i, i);
  }
  Vec x;
  for (int i = K - 1; i >= 0; --i) {
    double s = z(i);
    for (int k = i + 1; k < K; ++k) s -= L(k, i) * x(k);
    x(i) = s / L(i, i);
  }
  return x;
}

/// Accumulates the normal equations AᵀA·p = Aᵀb of a K-parameter linear model one row at a
/// time (fixed size, any number of rows).
template <int K>
class NormalEquations {
 public:
  using Row = Eigen::Matrix<double, K, 1>;
  void add(const Row& row, double rhs, double weight = 1.0) {
    ata_.noalias() += weight * row * row.transpose();
    atb_.noalias() += weight * rhs * row;
    rows_ += 1;
  }
  Result<Row, FitError> solve(double rel_tol = 1e-12) const {
    if (rows_ < K) return FitError::too_few_points;
    return solve_spd<K>(ata_, atb_, rel_tol);
  }
  const Eigen::Matrix<double, K, K>& ata() const { return ata_; }
  const Row& atb() const { return atb_; }
  int rows() const { return rows_; }

 private:
  Eigen::Matrix<double, K, K> ata_ = Eigen::Matrix<double, K, K>::Zero();
  Row atb_ = Row::Zero();
  int rows_ = 0;
};

/// A fixed-capacity set of (x, y) points for the fits above.
template <int Capacity>
class PointSet {
  static_assert(Capacity > 0 && Capacity <= kMaxFitPoints, "PointSet capacity out of range");

 public:
  static constexpr int kCapacity = Capacity;
  /// Appends a point; false (and nothing stored) when full.
  bool push(double x, double y) {
    if (n_ >= Capacity) return false;
    x_[static_cast<std::size_t>(n_)] = x;
    y_[static_cast<std::size_t>(n_)] = y;
    ++n_;
    return true;
  }
  void clear() { n_ = 0; }
  int size() const { return n_; }
  std::span<const double> x() const { return {x_.data(), static_cast<std::size_t>(n_)}; }
  std::span<const double> y() const { return {y_.data(), static_cast<std::size_t>(n_)}; }

 private:
  std::array<double, Capacity> x_{};
  std::array<double, Capacity> y_{};
  int n_ = 0;
};

}  // namespace visforce
