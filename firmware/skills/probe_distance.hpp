#pragma once
// The visually measured distance between a probe and an object (§8.3, non-parallel ECL): in
// an image that shows the probe's end as a dark disc and the dark object on a bright
// background, the gap along the approach direction from the disc's edge to the object's edge.
// A few parallel rays from the probe's centre are marched in sub-pixel steps: each leaves the
// disc (dark → bright) and meets the object (bright → dark); the crossings of the threshold
// are interpolated linearly. The gap is the mean over the rays that found both.

#include <cstdint>

#include "vision/image.hpp"

namespace visforce::skills {

struct ProbeGapConfig {
  std::uint8_t threshold = 120;  ///< grey level between object/probe and background
  int rays = 5;                  ///< parallel rays, `ray_spacing` px apart, centred on the probe
  double ray_spacing = 2.0;      ///< pixels
  double step = 0.5;             ///< pixels along the ray
  int min_rays = 3;              ///< fewer rays with both crossings: not visible
};

struct ProbeGap {
  bool visible = false;  ///< the object's edge was found beyond the probe
  double gap_px = 0.0;   ///< mean gap (pixels)
  int rays = 0;          ///< rays that found both crossings
};

/// Probe centre (u, v) and approach direction (du, dv) in pixel coordinates (v down). No
/// allocation.
ProbeGap probe_gap(const vision::ImageView& image, double u, double v, double du, double dv,
                   const ProbeGapConfig& cfg = {});

}  // namespace visforce::skills
