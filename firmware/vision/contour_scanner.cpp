#include "vision/contour_scanner.hpp"

#include <cmath>
#include <span>

#include <Eigen/Cholesky>
#include <Eigen/Core>

namespace visforce::vision {

const char* to_string(ScanStatus s) {
  switch (s) {
    case ScanStatus::ok: return "ok";
    case ScanStatus::no_start_point: return "no_start_point";
    case ScanStatus::too_few_points: return "too_few_points";
    case ScanStatus::jump: return "jump";
    case ScanStatus::fit_failed: return "fit_failed";
    case ScanStatus::invalid_config: return "invalid_config";
  }
  return "unknown";
}

namespace {

// One scan line: sample m sits at a = a0 + m of the scan frame; only the samples an edge search
// reads are filled in (fill_line).
struct LineSamples {
  int count = 0;
  double a0 = 0.0;
  int row = -1;           // rows: the image row
  double u_b = 0.0, v_b = 0.0;  // rotated: the pixel position of a = 0
};

struct Geometry {
  double u_c, v_c;      // frame origin, pixels
  double ca, sa;        // cos/sin of the frame angle
  bool rows;            // axis-aligned frame on integer rows: read pixels directly
  int half_length;
};

LineSamples line_geometry(const ImageView& img, const Geometry& g, double b) {
  LineSamples s;
  if (g.rows) {
    const double row = g.v_c - b;  // an integer for the even line spacings; rounded otherwise
    if (!(row >= -0.5)) return s;
    const int v = static_cast<int>(row + 0.5);
    if (v >= img.height()) return s;
    s.count = img.width() < kMaxLineLength ? img.width() : kMaxLineLength;
    s.a0 = -g.u_c;
    s.row = v;
    return s;
  }
  // Pixel position of scan-frame point (a, b): u = u_c + a·ca - b·sa, v = v_c - a·sa - b·ca.
  const double u_b = g.u_c - b * g.sa, v_b = g.v_c - b * g.ca;
  double a_lo = -1e9, a_hi = 1e9;
  auto clip = [&](double origin, double slope, double max) {
    // 0 <= origin + a·slope <= max
    if (std::fabs(slope) < 1e-12) {
      if (origin < 0.0 || origin > max) {
        a_lo = 1.0;
        a_hi = 0.0;
      }
      return;
    }
    double t0 = (0.0 - origin) / slope, t1 = (max - origin) / slope;
    if (t0 > t1) {
      const double t = t0;
      t0 = t1;
      t1 = t;
    }
    a_lo = t0 > a_lo ? t0 : a_lo;
    a_hi = t1 < a_hi ? t1 : a_hi;
  };
  clip(u_b, g.ca, img.width() - 1.0);
  clip(v_b, -g.sa, img.height() - 1.0);
  if (g.half_length >= 0) {
    a_lo = a_lo > -g.half_length ? a_lo : -g.half_length;
    a_hi = a_hi < g.half_length ? a_hi : g.half_length;
  }
  if (!(a_hi >= a_lo)) return s;
  const double first = std::ceil(a_lo - 1e-9);
  int count = static_cast<int>(std::floor(a_hi + 1e-9) - first) + 1;
  count = count > kMaxLineLength ? kMaxLineLength : count;
  s.count = count;
  s.a0 = first;
  s.u_b = u_b;
  s.v_b = v_b;
  return s;
}

// Fills samples [lo, hi) of the line into buf.
void fill_line(const ImageView& img, const Geometry& g, const LineSamples& s, int lo, int hi,
               std::array<float, kMaxLineLength>& buf) {
  lo = lo > 0 ? lo : 0;
  hi = hi < s.count ? hi : s.count;
  for (int m = lo; m < hi; ++m) {
    const double a = s.a0 + m;
    buf[static_cast<std::size_t>(m)] = static_cast<float>(sample_bilinear(img, s.u_b + a * g.ca, s.v_b - a * g.sa));
  }
}

// x = c0 + c1·y + c2·y² by least squares; its largest residual normal to the tangent at y = 0
// and its radius of curvature there. False when degenerate.
bool fit_curve(std::span<const double> x, std::span<const double> y, LineFit& tangent, double& radius) {
  const std::size_t n = x.size();
  if (n < 4) return false;
  Eigen::Matrix3d N = Eigen::Matrix3d::Zero();
  Eigen::Vector3d r = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d phi(1.0, y[i], y[i] * y[i]);
    N += phi * phi.transpose();
    r += phi * x[i];
  }
  const Eigen::LDLT<Eigen::Matrix3d> ldlt(N);
  if (ldlt.info() != Eigen::Success || !(std::fabs(ldlt.vectorD().minCoeff()) > 1e-9 * N.trace())) return false;
  const Eigen::Vector3d c = ldlt.solve(r);
  if (!c.allFinite()) return false;
  const double norm = std::sqrt(1.0 + c(1) * c(1));
  double sum2 = 0.0, worst = 0.0, mx = 0.0, my = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double e = std::fabs(x[i] - (c(0) + c(1) * y[i] + c(2) * y[i] * y[i])) / norm;
    sum2 += e * e;
    worst = e > worst ? e : worst;
    mx += x[i];
    my += y[i];
  }
  tangent = {};
  tangent.a = c(1);
  tangent.b = c(0);
  tangent.rms_residual = std::sqrt(sum2 / static_cast<double>(n));
  tangent.max_residual = worst;
  tangent.mean_x = mx / static_cast<double>(n);
  tangent.mean_y = my / static_cast<double>(n);
  tangent.n = static_cast<int>(n);
  radius = std::fabs(c(2)) > 1e-12 ? norm * norm * norm / (2.0 * std::fabs(c(2))) : 1e300;
  return true;
}

}  // namespace

void fit_tangent(ContourScan& scan, const ScanConfig& config) {
  std::array<double, kMaxScanLines> as{}, bs{};
  int n = 0;
  for (int k = 0; k < scan.n_lines; ++k) {
    const ScanPoint& p = scan.points[static_cast<std::size_t>(k)];
    if (p.status != EdgeStatus::ok) continue;
    as[static_cast<std::size_t>(n)] = p.a;
    bs[static_cast<std::size_t>(n)] = p.b;
    ++n;
  }
  scan.n_found = n;
  if (n < config.min_points || n < 2) {
    scan.status = ScanStatus::too_few_points;
    return;
  }
  const std::span<const double> sa(as.data(), static_cast<std::size_t>(n));
  const std::span<const double> sb(bs.data(), static_cast<std::size_t>(n));
  auto fit = config.use_tls ? fit_line_tls(sa, sb) : fit_line_ols(sa, sb);  // (6.9)
  if (!fit) {
    scan.status = ScanStatus::fit_failed;
    return;
  }
  scan.curved = false;
  if (fit->max_residual > config.max_residual && config.min_curve_radius > 0.0) {
    LineFit curve;
    double radius = 0.0;
    if (fit_curve(sa, sb, curve, radius) && curve.max_residual <= config.max_residual &&
        radius >= config.min_curve_radius) {
      fit = curve;
      scan.curved = true;
    }
  }
  TangentLine& t = scan.tangent;
  t.fit = *fit;
  const double angle = scan.frame_angle;
  const double theta_s = contour_angle(*fit);
  // The fitted line's point at b = 0 of the scan frame, in image-plane coordinates.
  const bool axis_aligned = angle == 0.0;  // rows: no trigonometry of the frame
  t.point_x = scan.origin_x_p + fit->b * (axis_aligned ? 1.0 : std::cos(angle));
  t.point_y = scan.origin_y_p + (axis_aligned ? 0.0 : fit->b * std::sin(angle));
  t.theta = theta_s + angle;
  if (config.orient_by_polarity) {
    // The normal (cos θ, sin θ) must point along +a where the grey level rises.
    int votes = 0;
    for (int k = 0; k < scan.n_lines; ++k) {
      const ScanPoint& p = scan.points[static_cast<std::size_t>(k)];
      if (p.status == EdgeStatus::ok) votes += p.rising ? 1 : -1;
    }
    const double along = std::cos(t.theta) * std::cos(angle) + std::sin(t.theta) * std::sin(angle);
    if ((votes >= 0) != (along > 0.0)) t.theta += t.theta > 0.0 ? -3.14159265358979323846 : 3.14159265358979323846;
  }
  if (axis_aligned && !config.orient_by_polarity) {
    t.x_p = t.point_x + t.point_y * -fit->a;  // tan θ = -a (6.9)
  } else {
    const double c = std::cos(t.theta);
    t.x_p = std::fabs(c) > 1e-9 ? t.point_x + t.point_y * std::tan(t.theta) : t.point_x;
  }
  scan.status = fit->max_residual > config.max_residual ? ScanStatus::jump : ScanStatus::ok;
}

ContourScan scan_contour(const ImageView& image, const ScanConfig& config) {
  ContourScan scan;
  const int n = config.n_lines;
  if (image.empty() || n < 2 || n > kMaxScanLines || config.line_spacing < 1 || image.width() < 5 ||
      image.height() < 5) {
    return scan;
  }
  scan.n_lines = n;
  const double c_x = config.principal.c_x >= 0.0 ? config.principal.c_x : 0.5 * (image.width() - 1);
  const double c_y = config.principal.c_y >= 0.0 ? config.principal.c_y : 0.5 * (image.height() - 1);
  Geometry g{};
  g.u_c = config.frame.u_c >= 0.0 ? config.frame.u_c : c_x;
  g.v_c = config.frame.v_c >= 0.0 ? config.frame.v_c : static_cast<double>(image.height() / 2);
  g.ca = std::cos(config.frame.angle);
  g.sa = std::sin(config.frame.angle);
  g.half_length = config.half_length;
  g.rows = config.frame.angle == 0.0 && std::floor(g.v_c) == g.v_c && config.half_length < 0;
  scan.origin_x_p = g.u_c - c_x;
  scan.origin_y_p = c_y - g.v_c;
  scan.frame_angle = config.frame.angle;
  std::array<StepSamples, kMaxScanLines> steps;

  std::array<float, kMaxLineLength> buf;
  IsefConfig isef = config.isef;
  const int margin = isef_margin(isef.b_isef);
  const int reach = margin + kIsefReach;
  const double mid = 0.5 * (n - 1);
  // Visit the centre line first, then alternately one line above and one below.
  const int centre = n / 2;
  int found = 0;
  double sum_b = 0, sum_a = 0, sum_bb = 0, sum_ab = 0;  // running OLS of a(b) for the window
  std::array<double, kMaxScanLines> a0s{};
  for (int step = 0; step < n; ++step) {
    const int offset = (step + 1) / 2;
    const int k = step == 0 ? centre : ((step % 2 == 1) ? centre + offset : centre - offset);
    if (k < 0 || k >= n) continue;
    ScanPoint& p = scan.points[static_cast<std::size_t>(k)];
    p.b = (k - mid) * config.line_spacing;
    const LineSamples s = line_geometry(image, g, p.b);
    if (s.count < 5) {
      p.status = EdgeStatus::line_too_short;
      if (step == 0) {
        scan.status = ScanStatus::no_start_point;
        return scan;
      }
      continue;
    }
    int begin = 0, end = s.count;
    if (found > 0) {
      // Tracking window around the prediction from the lines found so far (§6.4.3).
      double a_pred = sum_a / found;
      const double var_b = sum_bb - sum_b * sum_b / found;
      if (found >= 2 && var_b > 1e-9) {
        const double slope = (sum_ab - sum_a * sum_b / found) / var_b;
        a_pred = sum_a / found + slope * (p.b - sum_b / found);
      }
      const double idx = a_pred - s.a0;
      begin = static_cast<int>(std::floor(idx - config.search_half_width));
      end = static_cast<int>(std::ceil(idx + config.search_half_width)) + 1;
      begin = begin < 0 ? 0 : begin;
      end = end > s.count ? s.count : end;
      if (end - begin < 1) {
        p.status = EdgeStatus::no_edge;
        continue;
      }
    }
    // Rows are read in place; a rotated line is sampled only where the search reads it
    // (isef_margin: the filters' tails beyond weigh below 1e-3).
    EdgeResult e;
    if (s.row >= 0) {
      e = locate_edge(std::span<const std::uint8_t>(image.row(s.row), static_cast<std::size_t>(s.count)), isef, begin, end,
                      margin);
    } else {
      fill_line(image, g, s, begin - reach, end + reach, buf);
      e = locate_edge(std::span<const float>(buf.data(), static_cast<std::size_t>(s.count)), isef, begin, end, margin);
    }
    p.status = e.status;
    if (!e.ok()) {
      if (step == 0) {
        scan.status = ScanStatus::no_start_point;
        return scan;
      }
      continue;
    }
    p.a = s.a0 + e.edge.position;
    p.strength = e.edge.strength;
    p.rising = e.edge.rising;
    steps[static_cast<std::size_t>(k)] = e.edge.step;
    a0s[static_cast<std::size_t>(k)] = s.a0;
    if (config.lock_polarity) isef.polarity = p.rising ? EdgePolarity::dark_to_bright : EdgePolarity::bright_to_dark;
    ++found;
    sum_a += p.a;
    sum_b += p.b;
    sum_bb += p.b * p.b;
    sum_ab += p.a * p.b;
  }
  // step_area once more with what the whole scan knows: the slope (an edge near a pixel
  // border leaves part of its transition in the neighbour within the pixel's height) and the
  // side levels pooled over the lines (less noise than one line's 8 pixels each).
  if (isef.subpixel == SubpixelMethod::step_area && found >= 2) {
    const double var_b = sum_bb - sum_b * sum_b / found;
    const double slope = var_b > 1e-9 ? (sum_ab - sum_a * sum_b / found) / var_b : 0.0;
    const double spill = 0.5 * std::fabs(slope);
    float left_sum = 0.0f, right_sum = 0.0f;
    int n_step = 0;
    bool same_polarity = true;
    for (int k = 0; k < n; ++k) {
      const ScanPoint& p = scan.points[static_cast<std::size_t>(k)];
      const StepSamples& st = steps[static_cast<std::size_t>(k)];
      if (p.status != EdgeStatus::ok || !st.valid) continue;
      if (p.rising != scan.points[static_cast<std::size_t>(centre)].rising) same_polarity = false;
      left_sum += st.left;
      right_sum += st.right;
      ++n_step;
    }
    const bool pool = config.pool_levels && same_polarity && n_step >= 2;
    const float left = n_step > 0 ? left_sum / static_cast<float>(n_step) : 0.0f;
    const float right = n_step > 0 ? right_sum / static_cast<float>(n_step) : 0.0f;
    for (int k = 0; k < n; ++k) {
      ScanPoint& p = scan.points[static_cast<std::size_t>(k)];
      const StepSamples& st = steps[static_cast<std::size_t>(k)];
      if (p.status != EdgeStatus::ok || !st.valid) continue;
      double pos = 0.0;
      if (step_area_position(st, pool ? left : st.left, pool ? right : st.right, spill, isef.tail_sigmas, pos)) {
        p.a = a0s[static_cast<std::size_t>(k)] + pos;
      }
    }
  }
  for (int k = 0; k < n; ++k) {
    ScanPoint& p = scan.points[static_cast<std::size_t>(k)];
    if (p.status != EdgeStatus::ok) continue;
    p.u = g.u_c + p.a * g.ca - p.b * g.sa;
    p.v = g.v_c - p.a * g.sa - p.b * g.ca;
    p.x_p = p.u - c_x;
    p.y_p = c_y - p.v;
  }
  fit_tangent(scan, config);
  return scan;
}

}  // namespace visforce::vision
