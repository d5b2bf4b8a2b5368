#pragma once
// Synthetic test images for the timing programs (Google Benchmark and callgrind drivers).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>

#include "vision/image.hpp"

namespace visforce::timing {

/// A slanted anti-aliased edge: a linear ramp one pixel wide, dark (40) left, bright (200) right;
/// `x0` shifts it from the image centre, `slope` tilts it (pixels per row).
template <int W, int H>
void make_edge(vision::ImageBuffer<W, H>& buf, double x0, double slope) {
  auto mv = buf.mutable_view();
  for (int v = 0; v < mv.height(); ++v) {
    const double edge = 0.5 * (mv.width() - 1) + x0 + slope * (v - 0.5 * mv.height());
    for (int u = 0; u < mv.width(); ++u) {
      const double cov = std::clamp(edge - (u - 0.5), 0.0, 1.0);
      mv.at(u, v) = static_cast<std::uint8_t>(std::lround(200.0 - 160.0 * cov));
    }
  }
}

namespace detail {
// ∫ clamp(t, 0, 1) dt.
inline double ramp_integral(double t) { return t < 0.0 ? 0.0 : (t <= 1.0 ? 0.5 * t * t : t - 0.5); }
// Φ(t) integrated: ∫ Φ dt = t·Φ(t) + φ(t).
inline double phi_integral(double t) {
  return t * 0.5 * std::erfc(-t / std::sqrt(2.0)) + std::exp(-0.5 * t * t) / std::sqrt(2.0 * 3.14159265358979323846);
}
}  // namespace detail

/// A straight edge with known geometry for the precision figures (bench_vision --precision):
/// dark (40) left, bright (200) right, through image-plane point (x0, 0) relative to the
/// principal point ((w-1)/2, (h-1)/2), at contour angle `theta` of (6.9) (x_p = tan(-θ)·y_p +
/// x0). Each pixel holds the exact area of it on the dark side (blur = 0), or that area after a
/// Gaussian blur of `blur` px across the edge (8 sub-rows per pixel); then Gaussian grey noise
/// of `sigma` from `rng` (none when null), rounded to 8 bits.
template <int W, int H>
void make_aa_edge(vision::ImageBuffer<W, H>& buf, double x0, double theta, double blur = 0.0, double sigma = 0.0,
                  std::mt19937_64* rng = nullptr) {
  auto mv = buf.mutable_view();
  const double a = std::tan(-theta);
  const double cx = 0.5 * (mv.width() - 1), cy = 0.5 * (mv.height() - 1);
  std::normal_distribution<double> noise(0.0, 1.0);
  for (int v = 0; v < mv.height(); ++v) {
    const double ue = cx + x0 + a * (cy - v);  // the edge at the row's centre; du/dv = -a
    for (int u = 0; u < mv.width(); ++u) {
      double cov = 0.0;
      if (blur <= 0.0) {
        const double t0 = ue - (u - 0.5);
        cov = std::fabs(a) < 1e-12 ? std::clamp(t0, 0.0, 1.0)
                                   : (detail::ramp_integral(t0 + 0.5 * a) - detail::ramp_integral(t0 - 0.5 * a)) / a;
      } else {
        constexpr int kSub = 8;
        for (int k = 0; k < kSub; ++k) {
          const double e = ue - a * (-0.5 + (k + 0.5) / kSub);
          cov += blur * (detail::phi_integral((e - u + 0.5) / blur) - detail::phi_integral((e - u - 0.5) / blur));
        }
        cov /= kSub;
      }
      double g = 200.0 - 160.0 * cov;
      if (rng != nullptr && sigma > 0.0) g += sigma * noise(*rng);
      mv.at(u, v) = static_cast<std::uint8_t>(std::clamp(std::lround(g), 0L, 255L));
    }
  }
}

}  // namespace visforce::timing
