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

int isef_margin(double b_isef) {
  int m = 0;
  if (b_isef > 0.0 && b_isef < 1.0) {
    for (double p = 1.0; p > 1e-3 && m < kMaxLineLength; p *= b_isef) ++m;
  }
  return m < 10 ? 10 : m;
}

namespace {

// The two recursions of (3.18) for D1/D2 at j in [jb, je) (within 2 .. l-3): y_ld on
// [jb-1, je-2], y_rd on [jb+1, je], each started `margin` pixels outside (at the line's end when
// that is closer: then the values equal those of the whole line's filters); then D1 on [jb, je)
// when d1 is given.
template <class T>
void isef_range(std::span<const T> line, float b, int jb, int je, int margin, float* yld, float* yrd, float* d1) {
  const int l = static_cast<int>(line.size());
  const float a = 1.0f - b;
  const T* I = line.data();
  const int s0 = jb - 1 - margin > 0 ? jb - 1 - margin : 0;
  const int s1 = je + margin < l - 1 ? je + margin : l - 1;
  // The lead-in of each recursion is not stored (s0 <= jb - 1, s1 >= je); two pixels a turn.
  auto step = [a, b, I](float y_prev, int k) { return a * static_cast<float>(I[k]) + b * y_prev; };
  float y = static_cast<float>(I[s0]);
  int j = s0;
  for (; j + 2 <= jb - 1; j += 2) y = step(step(y, j + 1), j + 2);
  if (j < jb - 1) y = step(y, ++j);
  yld[j] = y;
  for (; j + 2 <= je - 2; j += 2) {
    yld[j + 1] = y = step(y, j + 1);
    yld[j + 2] = y = step(y, j + 2);
  }
  if (j < je - 2) yld[j + 1] = step(y, j + 1);
  y = static_cast<float>(I[s1]);
  j = s1;
  for (; j - 2 >= je; j -= 2) y = step(step(y, j - 1), j - 2);
  if (j > je) y = step(y, --j);
  yrd[j] = y;
  for (; j - 2 >= jb + 1; j -= 2) {
    yrd[j - 1] = y = step(y, j - 1);
    yrd[j - 2] = y = step(y, j - 2);
  }
  if (j > jb + 1) yrd[j - 1] = step(y, j - 1);
  if (d1 != nullptr) {
    for (int k = jb; k < je; ++k) d1[k] = yrd[k + 1] - yld[k - 1];  // (3.18)
  }
}

// The |D1| moment refinement around the zero crossing zc (SubpixelMethod::d1_moment); d1 must
// hold [zc - 11, zc + 11] within 2 .. l-3.
double d1_moment_position(const float* d1, int l, double zc, bool rising, const IsefConfig& config) {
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
  if (j0 < 2 || j1 > l - 3) return zc;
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
  return sw > 0.0 ? swj / sw : zc;
}

// The side levels and the pixels next to the edge pixel p for step_area.
template <class T>
StepSamples step_samples(std::span<const T> line, int p) {
  StepSamples st;
  const int l = static_cast<int>(line.size());
  const T* I = line.data();
  st.pixel = p;
  if (p - 3 < 0 || p + 3 >= l) return st;
  const int a0 = p - 10 > 0 ? p - 10 : 0;
  const int b1 = p + 10 < l - 1 ? p + 10 : l - 1;
  float sl = 0.0f, sr = 0.0f;
  for (int j = a0; j <= p - 3; ++j) sl += static_cast<float>(I[j]);
  for (int j = p + 3; j <= b1; ++j) sr += static_cast<float>(I[j]);
  st.n_left = p - 3 - a0 + 1;
  st.n_right = b1 - (p + 3) + 1;
  if (st.n_left < 2 || st.n_right < 2) return st;
  st.left = sl / static_cast<float>(st.n_left);
  st.right = sr / static_cast<float>(st.n_right);
  float ss = 0.0f;
  for (int j = a0; j <= p - 3; ++j) {
    const float e = static_cast<float>(I[j]) - st.left;
    ss += e * e;
  }
  for (int j = p + 3; j <= b1; ++j) {
    const float e = static_cast<float>(I[j]) - st.right;
    ss += e * e;
  }
  st.noise = std::sqrt(ss / static_cast<float>(st.n_left + st.n_right - 2));
  // The sides must be flat: their pixels next to the edge (3..6 away) at the level of those
  // farther out (7..10); otherwise the transition reaches into them (a strong blur).
  if (p - 10 >= 0 && p + 10 < l) {
    float ln = 0.0f, lf = 0.0f, rn = 0.0f, rf = 0.0f, lf2 = 0.0f, rf2 = 0.0f;
    for (int k = 3; k <= 6; ++k) {
      const float a = static_cast<float>(I[p - k - 4]), c = static_cast<float>(I[p + k + 4]);
      ln += static_cast<float>(I[p - k]);
      rn += static_cast<float>(I[p + k]);
      lf += a;
      rf += c;
      lf2 += a * a;
      rf2 += c * c;
    }
    // The noise from the far pixels alone (a transition reaching the near ones inflates st.noise).
    const float var = (lf2 - lf * lf * 0.25f + rf2 - rf * rf * 0.25f) / 6.0f;
    const float limit = 4.0f * (3.0f * std::sqrt(var > 0.0f ? var : 0.0f) + 1.0f);  // on sums of 4
    st.flat = std::fabs(ln - lf) <= limit && std::fabs(rn - rf) <= limit;
  }
  for (std::size_t k = 0; k < 7; ++k) st.grey[k] = static_cast<float>(I[p - 3 + static_cast<int>(k)]);
  st.valid = true;
  return st;
}

}  // namespace

bool step_area_position(const StepSamples& s, float left, float right, double spill, double tail_sigmas,
                        double& position) {
  if (!s.valid || !s.flat) return false;
  const float h = left - right;
  if (!(std::fabs(h) >= 1.0f)) return false;
  const float inv = 1.0f / h;
  // Significance threshold in units of the step: tail_sigmas noise deviations, at least one
  // grey level (the quantisation of a noise-free image).
  float tau = static_cast<float>(tail_sigmas) * s.noise;
  tau = (tau > 1.0f ? tau : 1.0f) * std::fabs(inv);
  // d(k): the fraction of pixel p+k at the left level (1 on the left side, 0 on the right).
  auto d = [&](int k) { return (s.grey[static_cast<std::size_t>(k + 3)] - right) * inv; };
  const float d0 = d(0);
  // Near a pixel border the edge may lie in the neighbour: within the slope's spill, or where
  // pixel p itself reads as one side's level within 2 noise deviations (the zero crossing
  // picked the wrong pixel, at low contrast).
  const float zone = static_cast<float>(spill) + 0.4f * tau;
  // At low contrast (the threshold above 15 % of the step) a blur's tails hide in the noise:
  // the neighbours always count.
  const bool wide = tau > 0.15f;
  int u0 = 0, u1 = 0;
  if (wide || std::fabs(1.0f - d(-1)) > tau || d0 < zone) u0 = -1;
  if (wide || std::fabs(d(1)) > tau || 1.0f - d0 < zone) u1 = 1;
  if (u0 == -1 && std::fabs(1.0f - d(-2)) > tau) u0 = -2;
  if (u1 == 1 && std::fabs(d(2)) > tau) u1 = 2;
  if ((u0 == -2 && std::fabs(1.0f - d(-3)) > tau) || (u1 == 2 && std::fabs(d(3)) > tau)) return false;
  // The transition covers pixels p+u0 .. p+u1: the left level fills the line up to the edge.
  float sum = 0.0f;
  for (int k = u0; k <= u1; ++k) sum += d(k);
  position = static_cast<double>(s.pixel + u0) - 0.5 + static_cast<double>(sum);
  return true;
}

namespace {

// The index of the largest D1 score in [jlo, jhi) (-1 when none is positive).
template <EdgePolarity P>
int strongest(const float* yld, const float* yrd, int jlo, int jhi, float& best_val) {
  int best = -1;
  for (int j = jlo; j < jhi; ++j) {
    const float v = yrd[j + 1] - yld[j - 1];  // D1 (3.18)
    const float score = P == EdgePolarity::dark_to_bright ? v : (P == EdgePolarity::bright_to_dark ? -v : std::fabs(v));
    if (score > best_val) {
      best_val = score;
      best = j;
    }
  }
  return best;
}

template <class T>
EdgeResult locate_edge_impl(std::span<const T> line, const IsefConfig& config, int search_begin, int search_end,
                            int margin) {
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
  std::array<float, kMaxLineLength> yld;
  std::array<float, kMaxLineLength> yrd;
  const float b = static_cast<float>(config.b_isef);
  // D1 on the search range and one pixel beyond (D2 next to the extremum); the moment
  // refinement reads D1 up to 11 pixels beyond.
  const int lo = search_begin, hi = search_end;
  const int ext = config.subpixel == SubpixelMethod::d1_moment ? 11 : 1;
  const int jb = lo - ext > 2 ? lo - ext : 2;
  const int je = hi + ext < l - 2 ? hi + ext : l - 2;
  const bool moment_now = config.subpixel == SubpixelMethod::d1_moment;
  if (jb < je) isef_range(line, b, jb, je, margin, yld.data(), yrd.data(), moment_now ? d1.data() : nullptr);

  // Extremum of D1 with the wanted sign inside the search range (D1 > 0 for a rising step);
  // D1 is 0 where (3.18) is not defined, which never counts.
  const int jlo = lo > 2 ? lo : 2, jhi = hi < l - 2 ? hi : l - 2;
  float best_val = 0.0f;
  int best = -1;
  switch (config.polarity) {
    case EdgePolarity::dark_to_bright: best = strongest<EdgePolarity::dark_to_bright>(yld.data(), yrd.data(), jlo, jhi, best_val); break;
    case EdgePolarity::bright_to_dark: best = strongest<EdgePolarity::bright_to_dark>(yld.data(), yrd.data(), jlo, jhi, best_val); break;
    case EdgePolarity::either: best = strongest<EdgePolarity::either>(yld.data(), yrd.data(), jlo, jhi, best_val); break;
  }
  if (best < 0 || static_cast<double>(best_val) < config.min_contrast) {
    r.status = EdgeStatus::no_edge;
    return r;
  }
  if (best < 2 || best > l - 3) {
    r.status = EdgeStatus::at_border;
    return r;
  }
  const bool rising = yrd[static_cast<std::size_t>(best + 1)] - yld[static_cast<std::size_t>(best - 1)] > 0.0f;
  // Zero crossing of D2 next to the extremum: between best-1 and best, or best and best+1.
  // A rising step has D2 > 0 before the edge and D2 < 0 after it. (Fig. 3.26)
  // D2 of (3.18), needed at best-1 .. best+1 only.
  auto sgn = [&](int j) {
    const auto k = static_cast<std::size_t>(j);
    const float d2 = yrd[k + 1] + yld[k - 1] - 2.0f * static_cast<float>(line[k]);
    return rising ? d2 : -d2;
  };
  double zc = -1.0;
  for (int j = best - 1; j <= best; ++j) {
    if (j < 2 || j + 1 > l - 3) continue;
    const double a = static_cast<double>(sgn(j)), c = static_cast<double>(sgn(j + 1));
    if (a >= 0.0 && c < 0.0) {
      zc = j + a / (a - c);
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

  bool moment = moment_now;
  if (config.subpixel == SubpixelMethod::step_area) {
    r.edge.step = step_samples(line, static_cast<int>(std::floor(zc + 0.5)));
    double pos = zc;
    const StepSamples& st = r.edge.step;
    if (step_area_position(st, st.left, st.right, 0.0, config.tail_sigmas, pos)) {
      r.edge.position = pos;
    } else {
      // A transition wider than step_area covers: the moment of |D1| (its D1 first).
      r.edge.step.valid = false;
      const int mb = best - 12 > 2 ? best - 12 : 2;
      const int me = best + 13 < l - 2 ? best + 13 : l - 2;
      isef_range(line, b, mb, me, margin, yld.data(), yrd.data(), d1.data());
      moment = true;
    }
  }
  if (moment) r.edge.position = d1_moment_position(d1.data(), l, zc, rising, config);
  r.status = EdgeStatus::ok;
  return r;
}

}  // namespace

EdgeResult locate_edge(std::span<const float> line, const IsefConfig& config, int search_begin, int search_end) {
  return locate_edge_impl(line, config, search_begin, search_end, isef_margin(config.b_isef));
}

EdgeResult locate_edge(std::span<const float> line, const IsefConfig& config, int search_begin, int search_end,
                       int margin) {
  return locate_edge_impl(line, config, search_begin, search_end, margin);
}

EdgeResult locate_edge(std::span<const std::uint8_t> line, const IsefConfig& config, int search_begin, int search_end,
                       int margin) {
  return locate_edge_impl(line, config, search_begin, search_end, margin);
}

}  // namespace visforce::vision
