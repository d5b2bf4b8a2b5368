#pragma once
// Curvature from successive tangents (§3.8.1): κ is the slope of the contour angle θ against
// the arc length s, estimated by least squares over m tangents placed symmetrically around the
// point of interest: θ(i) = κ·s(i) + c, i = 1..m (3.21), (6.19). Angles are unwrapped first so a
// sequence crossing ±π keeps its slope.

#include <cstdint>
#include <span>

#include "core/least_squares.hpp"

namespace visforce::vision {

/// Largest m (tangents per curvature estimate); the book's experiments use 5 to 15.
inline constexpr int kMaxCurvatureTangents = 64;

enum class CurvatureMethod : std::uint8_t {
  least_squares,        ///< OLS of θ on s (3.21)
  total_least_squares,  ///< orthogonal fit with θ scaled by `tls_angle_scale` (6.19)
};

struct CurvatureConfig {
  CurvatureMethod method = CurvatureMethod::least_squares;
  double tls_angle_scale = 100.0;  ///< mm (or px) per rad, makes θ commensurate with s for TLS
};

struct CurvatureEstimate {
  double kappa = 0.0;         ///< 1/length unit of s (1/px for image data, 1/mm for the path)
  double theta_at_mean = 0.0; ///< fitted θ at the mean arc length
  double mean_s = 0.0;
  double rms_residual = 0.0;  ///< rad
  int m = 0;
};

/// κ by least squares over the m pairs (s(i), θ(i)). (3.21), (6.19)
Result<CurvatureEstimate, FitError> estimate_curvature(std::span<const double> s, std::span<const double> theta,
                                                       const CurvatureConfig& config = {});

/// Arc lengths of a polyline: s(0) = s0, s(i) = s(i-1) + |p(i) - p(i-1)|. Writes x.size() values;
/// false when the spans differ in size or `s` is too short.
bool arc_lengths(std::span<const double> x, std::span<const double> y, std::span<double> s, double s0 = 0.0);

/// Wraps an angle to (-π, π].
double wrap_angle(double a);

}  // namespace visforce::vision
