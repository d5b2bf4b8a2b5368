#include "skills/probe_distance.hpp"

#include <cmath>

namespace visforce::skills {

namespace {
double grey_at(const vision::ImageView& im, double u, double v, bool& inside) {
  const int u0 = static_cast<int>(std::floor(u));
  const int v0 = static_cast<int>(std::floor(v));
  inside = u0 >= 0 && v0 >= 0 && u0 + 1 < im.width() && v0 + 1 < im.height();
  if (!inside) return 0.0;
  const double a = u - u0, b = v - v0;
  return (1 - a) * (1 - b) * im.at(u0, v0) + a * (1 - b) * im.at(u0 + 1, v0) + (1 - a) * b * im.at(u0, v0 + 1) +
         a * b * im.at(u0 + 1, v0 + 1);
}
}  // namespace

ProbeGap probe_gap(const vision::ImageView& image, double u, double v, double du, double dv, const ProbeGapConfig& cfg) {
  ProbeGap out;
  const double n = std::hypot(du, dv);
  if (!(n > 0.0) || image.width() < 2 || image.height() < 2) return out;
  du /= n;
  dv /= n;
  const double thr = cfg.threshold;
  double sum = 0.0;
  for (int k = 0; k < cfg.rays; ++k) {
    const double o = (k - 0.5 * (cfg.rays - 1)) * cfg.ray_spacing;
    const double su = u - dv * o, sv = v + du * o;  // offset across the ray
    bool inside = true;
    double prev = grey_at(image, su, sv, inside);
    if (!inside || prev >= thr) continue;  // the ray must start on the probe
    double exit_t = -1.0;
    bool found = false;
    for (double t = cfg.step;; t += cfg.step) {
      const double g = grey_at(image, su + du * t, sv + dv * t, inside);
      if (!inside) break;
      if (exit_t < 0.0 && prev < thr && g >= thr) {
        exit_t = t - cfg.step + cfg.step * (thr - prev) / (g - prev);  // leaving the disc
      } else if (exit_t >= 0.0 && prev >= thr && g < thr) {
        const double entry_t = t - cfg.step + cfg.step * (prev - thr) / (prev - g);  // meeting the object
        sum += entry_t - exit_t;
        found = true;
        break;
      }
      prev = g;
    }
    if (found) ++out.rays;
  }
  out.visible = out.rays >= cfg.min_rays;
  if (out.rays > 0) out.gap_px = sum / out.rays;
  return out;
}

}  // namespace visforce::skills
