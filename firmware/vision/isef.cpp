#include "vision/isef.hpp"

#include <array>
#include <cmath>

#include "vision/image.hpp"

namespace visforce::vision {

const char* to_string(EdgeStatus s) {
  switch (s) {
    case EdgeStatus::ok: return "ok";
    case EdgeStatus::no_edge: return "no_edge";
    case EdgeStatus::no_zero_crossing: return "no_zero_crossing";
    case EdgeStatus::at_border: return "at_border";
    case EdgeStatus::line_too_short: return "line_too_short";
    case EdgeStatus::invalid_argument: return "invalid_argument";
  }
  return "unknown";
}

bool isef_derivatives(std::span<const float> line, double b_isef, std::span<float> d1, std::span<float> d2) {
  const int l = static_cast<int>(line.size());
  if (l < 5 || l > kMaxLineLength || d1.size() < line.size() || d2.size() < line.size()) return false;
  if (!(b_isef > 0.0 && b_isef < 1.0)) return false;
  const float b = static_cast<float>(b_isef), a = 1.0f - b;
  // Right-to-left and left-to-right exponential filters, started at the line's end values.
  std::array<float, kMaxLineLength> yrd;
  std::array<float, kMaxLineLength> yld;
  yrd[static_cast<std::size_t>(l - 1)] = line[static_cast<std::size_t>(l - 1)];
  for (int j = l - 2; j >= 0; --j) {
    yrd[static_cast<std::size_t>(j)] = a * line[static_cast<std::size_t>(j)] + b * yrd[static_cast<std::size_t>(j + 1)];
  }
  yld[0] = line[0];
  for (int j = 1; j < l; ++j) {
    yld[static_cast<std::size_t>(j)] = a * line[static_cast<std::size_t>(j)] + b * yld[static_cast<std::size_t>(j - 1)];
  }
  // (3.18)
  for (int j = 0; j < l; ++j) {
    const auto k = static_cast<std::size_t>(j);
    if (j < 2 || j > l - 3) {
      d1[k] = 0.0f;
      d2[k] = 0.0f;
      continue;
    }
    d1[k] = yrd[k + 1] - yld[k - 1];
    d2[k] = yrd[k + 1] + yld[k - 1] - 2.0f * line[k];
  }
  return true;
}

EdgeResult locate_edge(std::span<const float> line, const IsefConfig& config, int search_begin, int search_end) {
  EdgeResult r;
  const int l = static_cast<int>(line.size());
  if (l < 5 || l > kMaxLineLength) {
    r.status = EdgeStatus::line_too_short;
    return r;
  }
  if (search_end < 0) search_end = l;
  if (!(config.b_isef > 0.0 && config.b_isef < 1.0) || search_begin < 0 || search_end > l ||
      search_begin >= search_end) {
    r.status = EdgeStatus::invalid_argument;
    return r;
  }
  std::array<float, kMaxLineLength> d1;
  std::array<float, kMaxLineLength> d2;
  const std::span<float> s1(d1.data(), line.size()), s2(d2.data(), line.size());
  isef_derivatives(line, config.b_isef, s1, s2);

  // Extremum of D1 with the wanted sign inside the search range (D1 > 0 for a rising step).
  const int lo = search_begin, hi = search_end;
  int best = -1;
  float best_val = 0.0f;
  for (int j = lo; j < hi; ++j) {
    const float v = d1[static_cast<std::size_t>(j)];
    float score = 0.0f;
    switch (config.polarity) {
      case EdgePolarity::dark_to_bright: score = v; break;
      case EdgePolarity::bright_to_dark: score = -v; break;
      case EdgePolarity::either: score = std::fabs(v); break;
    }
    if (score > best_val) {
      best_val = score;
      best = j;
    }
  }
  if (best < 0 || static_cast<double>(best_val) < config.min_contrast) {
    r.status = EdgeStatus::no_edge;
    return r;
  }
  if (best < 2 || best > l - 3) {
    r.status = EdgeStatus::at_border;
    return r;
  }
  const bool rising = d1[static_cast<std::size_t>(best)] > 0.0f;
  // Zero crossing of D2 next to the extremum: between best-1 and best, or best and best+1.
  // A rising step has D2 > 0 before the edge and D2 < 0 after it. (Fig. 3.26)
  auto sgn = [&](int j) { return rising ? d2[static_cast<std::size_t>(j)] : -d2[static_cast<std::size_t>(j)]; };
  double zc = -1.0;
  for (int j = best - 1; j <= best; ++j) {
    if (j < 2 || j + 1 > l - 3) continue;
    const double a = static_cast<double>(sgn(j)), b = static_cast<double>(sgn(j + 1));
    if (a >= 0.0 && b < 0.0) {
      zc = j + a / (a - b);
      break;
    }
  }
  if (zc < 0.0) {
    // A plateau of D1 over two pixels puts the crossing exactly on a pixel.
    if (sgn(best) == 0.0f) zc = best;
  }
  if (zc < 0.0) {
    r.status = EdgeStatus::no_zero_crossing;
    return r;
  }
  r.edge.zero_crossing = zc;
  r.edge.position = zc;
  r.edge.strength = static_cast<double>(best_val);
  r.edge.rising = rising;

  if (config.subpixel == SubpixelMethod::d1_moment) {
    int k = config.moment_half_width;
    if (k <= 0) {
      k = static_cast<int>(std::ceil(std::log(0.05) / std::log(config.b_isef)));
      k = k < 2 ? 2 : (k > 10 ? 10 : k);
    }
    // Window [zc - k - 1/2, zc + k + 1/2] with fractional weights at its ends, so that it is
    // symmetric about the first estimate whatever its fraction.
    const double w_lo = zc - k - 0.5, w_hi = zc + k + 0.5;
    const int j0 = static_cast<int>(std::floor(w_lo + 0.5));
    const int j1 = static_cast<int>(std::floor(w_hi + 0.5));
    if (j0 >= 2 && j1 <= l - 3) {
      double sw = 0.0, swj = 0.0;
      for (int j = j0; j <= j1; ++j) {
        const double lo_edge = (j - 0.5) > w_lo ? (j - 0.5) : w_lo;
        const double hi_edge = (j + 0.5) < w_hi ? (j + 0.5) : w_hi;
        const double frac = hi_edge - lo_edge;
        if (frac <= 0.0) continue;
        double v = static_cast<double>(d1[static_cast<std::size_t>(j)]);
        v = rising ? v : -v;
        if (v <= 0.0) continue;  // only the lobe of this edge
        sw += frac * v;
        swj += frac * v * j;
      }
      if (sw > 0.0) r.edge.position = swj / sw;
    }
  }
  r.status = EdgeStatus::ok;
  return r;
}

}  // namespace visforce::vision
