#pragma once
// Synthetic test images for the timing programs (Google Benchmark and callgrind drivers).
#include <algorithm>
#include <cmath>
#include <cstdint>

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

}  // namespace visforce::timing
