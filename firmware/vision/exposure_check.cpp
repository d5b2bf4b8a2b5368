#include "vision/exposure_check.hpp"

namespace visforce::vision {

ExposureCheck check_exposure(const ImageView& image, const ExposureCheckConfig& cfg) {
  ExposureCheck out;
  if (image.empty() || cfg.step < 1) return out;
  const int low = cfg.rail_margin, high = 255 - cfg.rail_margin;
  for (int v = cfg.step / 2; v < image.height(); v += cfg.step) {
    const std::uint8_t* row = image.row(v);
    for (int u = cfg.step / 2; u < image.width(); u += cfg.step) {
      const int g = row[u];
      ++out.samples;
      out.at_black += g <= low;
      out.at_white += g >= high;
    }
  }
  out.exposed = out.samples > 0 &&
                static_cast<double>(out.at_black) <= cfg.max_rail_fraction * out.samples &&
                static_cast<double>(out.at_white) <= cfg.max_rail_fraction * out.samples;
  return out;
}

}  // namespace visforce::vision
