#pragma once
// Is there a picture at all? A camera with its lens covered or its lamp off gives a black
// image, one blinded by glare or with its iris wide open a white one: grey levels at a rail of
// the 8-bit range carry no information about the scene, so no feature measured in such an image
// means anything, not even "no feature here". The check samples the image on a sparse grid and
// calls it unexposed when nearly every sample sits within a few grey levels of 0 or of 255. A
// dim or uniform but exposed scene (a plain plate while searching for its edge) passes.

#include <cstdint>

#include "vision/image.hpp"

namespace visforce::vision {

struct ExposureCheckConfig {
  int step = 4;                     ///< sample every step-th pixel of every step-th row
  std::uint8_t rail_margin = 4;     ///< within this of 0 or 255 is "at the rail"
  double max_rail_fraction = 0.95;  ///< more samples at a rail than this: unexposed
};

struct ExposureCheck {
  int samples = 0;
  int at_black = 0;  ///< samples <= rail_margin
  int at_white = 0;  ///< samples >= 255 - rail_margin
  bool exposed = false;
};

/// An empty image is not exposed. No allocation.
ExposureCheck check_exposure(const ImageView& image, const ExposureCheckConfig& cfg = {});

}  // namespace visforce::vision
