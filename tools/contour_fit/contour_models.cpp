#include "contour_models.hpp"

#include <algorithm>
#include <cmath>
#include <span>

#include "core/units.hpp"
#include "vision/curvature.hpp"

namespace visforce::contour_fit {

namespace {

// Least squares min |A c - b| by Householder QR (A is rows × cols, row-major); empty when rank
// deficient. Small sizes only (polynomial windows, the conic).
std::vector<double> solve_least_squares(std::vector<double> A, std::vector<double> b, int rows, int cols) {
  if (rows < cols) return {};
  auto at = [&](int r, int c) -> double& { return A[static_cast<std::size_t>(r) * cols + c]; };
  std::vector<double> diag(static_cast<std::size_t>(cols));
  double scale = 0.0;
  for (double v : A) scale = std::max(scale, std::fabs(v));
  for (int k = 0; k < cols; ++k) {
    double norm = 0.0;
    for (int r = k; r < rows; ++r) norm += at(r, k) * at(r, k);
    norm = std::sqrt(norm);
    if (norm <= 1e-12 * std::max(scale, 1e-300)) return {};
    const double alpha = at(k, k) > 0 ? -norm : norm;
    // v = a_k - alpha e_k, stored in column k below the diagonal.
    at(k, k) -= alpha;
    double vnorm2 = 0.0;
    for (int r = k; r < rows; ++r) vnorm2 += at(r, k) * at(r, k);
    for (int c = k + 1; c < cols; ++c) {
      double dot = 0.0;
      for (int r = k; r < rows; ++r) dot += at(r, k) * at(r, c);
      const double f = 2.0 * dot / vnorm2;
      for (int r = k; r < rows; ++r) at(r, c) -= f * at(r, k);
    }
    double dot = 0.0;
    for (int r = k; r < rows; ++r) dot += at(r, k) * b[static_cast<std::size_t>(r)];
    const double f = 2.0 * dot / vnorm2;
    for (int r = k; r < rows; ++r) b[static_cast<std::size_t>(r)] -= f * at(r, k);
    diag[static_cast<std::size_t>(k)] = alpha;
  }
  std::vector<double> x(static_cast<std::size_t>(cols));
  for (int k = cols - 1; k >= 0; --k) {
    double s = b[static_cast<std::size_t>(k)];
    for (int c = k + 1; c < cols; ++c) s -= at(k, c) * x[static_cast<std::size_t>(c)];
    x[static_cast<std::size_t>(k)] = s / diag[static_cast<std::size_t>(k)];
  }
  return x;
}

// Value, first and second derivative at t0 of a polynomial of `degree` fitted (LS, or exactly
// when the window has degree + 1 points) to (t_i, v_i), in coordinates centred on t0 and scaled.
bool local_polynomial(const std::vector<double>& t, const std::vector<double>& v, int first, int count, int degree,
                      double t0, double& f, double& df, double& d2f) {
  double h = 0.0;
  for (int i = first; i < first + count; ++i) h = std::max(h, std::fabs(t[static_cast<std::size_t>(i)] - t0));
  if (h <= 0.0) return false;
  const int cols = degree + 1;
  std::vector<double> A(static_cast<std::size_t>(count) * cols), b(static_cast<std::size_t>(count));
  for (int i = 0; i < count; ++i) {
    const double tt = (t[static_cast<std::size_t>(first + i)] - t0) / h;
    double p = 1.0;
    for (int c = 0; c < cols; ++c) {
      A[static_cast<std::size_t>(i) * cols + c] = p;
      p *= tt;
    }
    b[static_cast<std::size_t>(i)] = v[static_cast<std::size_t>(first + i)];
  }
  const auto c = solve_least_squares(A, b, count, cols);
  if (c.empty()) return false;
  f = c[0];
  df = cols > 1 ? c[1] / h : 0.0;
  d2f = cols > 2 ? 2.0 * c[2] / (h * h) : 0.0;
  return true;
}

// Derivatives of a 1-D interpolating spline through (t_i, v_i) at the knots.
struct KnotDerivatives {
  std::vector<double> d1, d2;
};

KnotDerivatives natural_spline(const std::vector<double>& t, const std::vector<double>& v) {
  const std::size_t n = t.size();
  KnotDerivatives out{std::vector<double>(n), std::vector<double>(n)};
  if (n < 3) return out;
  std::vector<double> h(n - 1), M(n, 0.0), a(n), bb(n), c(n), r(n);
  for (std::size_t i = 0; i + 1 < n; ++i) h[i] = t[i + 1] - t[i];
  // (B.9) with natural ends M_0 = M_{n-1} = 0: tridiagonal system for the second derivatives.
  for (std::size_t i = 1; i + 1 < n; ++i) {
    a[i] = h[i - 1];
    bb[i] = 2.0 * (h[i - 1] + h[i]);
    c[i] = h[i];
    r[i] = 6.0 * ((v[i + 1] - v[i]) / h[i] - (v[i] - v[i - 1]) / h[i - 1]);
  }
  for (std::size_t i = 2; i + 1 < n; ++i) {  // Thomas algorithm
    const double m = a[i] / bb[i - 1];
    bb[i] -= m * c[i - 1];
    r[i] -= m * r[i - 1];
  }
  for (std::size_t i = n - 2; i >= 1; --i) {
    M[i] = (r[i] - (i + 2 < n ? c[i] * M[i + 1] : 0.0)) / bb[i];
    if (i == 1) break;
  }
  for (std::size_t i = 0; i < n; ++i) {
    out.d2[i] = M[i];
    if (i + 1 < n) {
      out.d1[i] = (v[i + 1] - v[i]) / h[i] - h[i] * (2.0 * M[i] + M[i + 1]) / 6.0;
    } else {
      out.d1[i] = (v[i] - v[i - 1]) / h[i - 1] + h[i - 1] * (M[i - 1] + 2.0 * M[i]) / 6.0;
    }
  }
  return out;
}

KnotDerivatives hermite_spline(const std::vector<double>& t, const std::vector<double>& v) {
  const std::size_t n = t.size();
  KnotDerivatives out{std::vector<double>(n), std::vector<double>(n)};
  if (n < 3) return out;
  std::vector<double> h(n - 1), d(n - 1), m(n);
  for (std::size_t i = 0; i + 1 < n; ++i) {
    h[i] = t[i + 1] - t[i];
    d[i] = (v[i + 1] - v[i]) / h[i];
  }
  // Slopes (B.10): zero at a sign change of the secants, zero on flat segments, same sign as
  // the secant otherwise, limited against overshoot (Fritsch–Carlson).
  m[0] = d[0];
  m[n - 1] = d[n - 2];
  for (std::size_t i = 1; i + 1 < n; ++i) m[i] = d[i - 1] * d[i] <= 0.0 ? 0.0 : 0.5 * (d[i - 1] + d[i]);
  for (std::size_t i = 0; i + 1 < n; ++i) {
    if (d[i] == 0.0) {
      m[i] = m[i + 1] = 0.0;
      continue;
    }
    const double al = m[i] / d[i], be = m[i + 1] / d[i];
    if (al < 0.0) m[i] = 0.0;
    if (be < 0.0) m[i + 1] = 0.0;
    const double s = al * al + be * be;
    if (s > 9.0) {
      const double tau = 3.0 / std::sqrt(s);
      m[i] = tau * al * d[i];
      m[i + 1] = tau * be * d[i];
    }
  }
  for (std::size_t i = 0; i < n; ++i) {
    out.d1[i] = m[i];
    // Second derivative of the segment to the right at its start, of the one to the left at
    // its end; the spline is only C1, so the two differ: take their mean.
    double sum = 0.0;
    int k = 0;
    if (i + 1 < n) {
      sum += (6.0 * d[i] - 4.0 * m[i] - 2.0 * m[i + 1]) / h[i];
      ++k;
    }
    if (i > 0) {
      sum += (-6.0 * d[i - 1] + 2.0 * m[i - 1] + 4.0 * m[i]) / h[i - 1];
      ++k;
    }
    out.d2[i] = sum / k;
  }
  return out;
}

bool strictly_monotonic(const std::vector<double>& t, double& direction) {
  if (t.size() < 2) return false;
  direction = t.back() > t.front() ? 1.0 : -1.0;
  for (std::size_t i = 1; i < t.size(); ++i) {
    if ((t[i] - t[i - 1]) * direction <= 0.0) return false;
  }
  return true;
}

// θ and κ of x = X(y) travelled with sign(dy/ds) = dir. (B.11)
void from_graph(double dx, double d2x, double dir, ProfileSample& s) {
  s.theta = std::atan2(-dir * dx, dir);
  s.kappa = -dir * d2x / std::pow(1.0 + dx * dx, 1.5);
}

// θ and κ of a parameterised curve (x(w), y(w)), w increasing along the points. (B.14)
void from_parametric(double dx, double dy, double d2x, double d2y, ProfileSample& s) {
  s.theta = std::atan2(-dx, dy);
  s.kappa = (dx * d2y - dy * d2x) / std::pow(dx * dx + dy * dy, 1.5);
}

int window_start(int k, int w, int n) {
  int first = k - (w - 1) / 2;
  first = std::max(0, std::min(first, n - w));
  return first;
}

Profile tangent_profile(const std::vector<Point>& pts, const std::vector<double>& s, const FitOptions& o) {
  Profile p{Model::tangent, {}, {}};
  const int n = static_cast<int>(pts.size());
  const int half = o.tangent_points / 2;
  std::vector<double> theta(static_cast<std::size_t>(n), 0.0);
  std::vector<bool> ok(static_cast<std::size_t>(n), false);
  p.samples.resize(static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k) {
    ProfileSample& smp = p.samples[static_cast<std::size_t>(k)];
    smp.index = k;
    smp.s = s[static_cast<std::size_t>(k)];
    smp.x = pts[static_cast<std::size_t>(k)].x;
    smp.y = pts[static_cast<std::size_t>(k)].y;
    if (k - half < 0 || k + half >= n) continue;
    // Orthogonal (TLS) line through the window, (B.1) / (6.9), in any orientation.
    double mx = 0, my = 0;
    for (int i = k - half; i <= k + half; ++i) {
      mx += pts[static_cast<std::size_t>(i)].x;
      my += pts[static_cast<std::size_t>(i)].y;
    }
    const int cnt = 2 * half + 1;
    mx /= cnt;
    my /= cnt;
    double sxx = 0, syy = 0, sxy = 0;
    for (int i = k - half; i <= k + half; ++i) {
      const double dx = pts[static_cast<std::size_t>(i)].x - mx, dy = pts[static_cast<std::size_t>(i)].y - my;
      sxx += dx * dx;
      syy += dy * dy;
      sxy += dx * dy;
    }
    const double phi = 0.5 * std::atan2(2.0 * sxy, sxx - syy);
    double tx = std::cos(phi), ty = std::sin(phi);
    const Point& a = pts[static_cast<std::size_t>(k - half)];
    const Point& b = pts[static_cast<std::size_t>(k + half)];
    if (tx * (b.x - a.x) + ty * (b.y - a.y) < 0.0) {
      tx = -tx;
      ty = -ty;
    }
    theta[static_cast<std::size_t>(k)] = std::atan2(-tx, ty);
    ok[static_cast<std::size_t>(k)] = true;
    const double along = (smp.x - mx) * tx + (smp.y - my) * ty;
    smp.x = mx + along * tx;
    smp.y = my + along * ty;
    smp.theta = theta[static_cast<std::size_t>(k)];
  }
  // κ by least squares over m tangents centred on k. (B.3)
  const int mh = o.curvature_tangents / 2;
  for (int k = 0; k < n; ++k) {
    if (k - mh < 0 || k + mh >= n) continue;
    bool all = true;
    for (int i = k - mh; i <= k + mh; ++i) all = all && ok[static_cast<std::size_t>(i)];
    if (!all) continue;
    const auto e = vision::estimate_curvature(
        std::span<const double>(s.data() + (k - mh), static_cast<std::size_t>(2 * mh + 1)),
        std::span<const double>(theta.data() + (k - mh), static_cast<std::size_t>(2 * mh + 1)));
    if (!e) continue;
    p.samples[static_cast<std::size_t>(k)].kappa = e->kappa;
    p.samples[static_cast<std::size_t>(k)].valid = true;
  }
  return p;
}

Profile conic_profile(const std::vector<Point>& pts, const std::vector<double>& s) {
  Profile p{Model::conic, {}, {}};
  const int n = static_cast<int>(pts.size());
  p.samples.resize(static_cast<std::size_t>(n));
  double mx = 0, my = 0;
  for (const Point& q : pts) {
    mx += q.x;
    my += q.y;
  }
  mx /= n;
  my /= n;
  double sc = 0;
  for (const Point& q : pts) sc += (q.x - mx) * (q.x - mx) + (q.y - my) * (q.y - my);
  sc = std::sqrt(sc / n);
  for (int k = 0; k < n; ++k) {
    p.samples[static_cast<std::size_t>(k)].index = k;
    p.samples[static_cast<std::size_t>(k)].s = s[static_cast<std::size_t>(k)];
  }
  if (n < 5 || !(sc > 0)) {
    p.note = "needs at least 5 distinct points";
    return p;
  }
  // a x² + b xy + c y² + d x + e y + 1 = 0 in centred, scaled coordinates, least squares. (B.4)
  std::vector<double> A(static_cast<std::size_t>(n) * 5), rhs(static_cast<std::size_t>(n), -1.0);
  for (int i = 0; i < n; ++i) {
    const double x = (pts[static_cast<std::size_t>(i)].x - mx) / sc, y = (pts[static_cast<std::size_t>(i)].y - my) / sc;
    double* r = &A[static_cast<std::size_t>(i) * 5];
    r[0] = x * x;
    r[1] = x * y;
    r[2] = y * y;
    r[3] = x;
    r[4] = y;
  }
  const auto c = solve_least_squares(A, rhs, n, 5);
  if (c.empty()) {
    p.note = "conic fit is singular";
    return p;
  }
  const double a = c[0], b = c[1], cc = c[2], d = c[3], e = c[4];
  for (int k = 0; k < n; ++k) {
    ProfileSample& smp = p.samples[static_cast<std::size_t>(k)];
    const double xk = (pts[static_cast<std::size_t>(k)].x - mx) / sc, yk = (pts[static_cast<std::size_t>(k)].y - my) / sc;
    // Point of the conic on the line y = y_k nearest the data point (quadratic in x).
    const double qa = a, qb = b * yk + d, qc = cc * yk * yk + e * yk + 1.0;
    double x = 0.0;
    if (std::fabs(qa) < 1e-12) {
      if (std::fabs(qb) < 1e-12) continue;
      x = -qc / qb;
    } else {
      const double disc = qb * qb - 4 * qa * qc;
      if (disc < 0) continue;
      const double r1 = (-qb + std::sqrt(disc)) / (2 * qa), r2 = (-qb - std::sqrt(disc)) / (2 * qa);
      x = std::fabs(r1 - xk) < std::fabs(r2 - xk) ? r1 : r2;
    }
    const double y = yk;
    const double Fx = 2 * a * x + b * y + d, Fy = b * x + 2 * cc * y + e;
    const double Fxx = 2 * a, Fxy = b, Fyy = 2 * cc;
    const double g2 = Fx * Fx + Fy * Fy;
    if (g2 <= 0) continue;
    // Tangent (-F_y, F_x) oriented along the point order.
    const int k0 = std::max(0, k - 1), k1 = std::min(n - 1, k + 1);
    const double ox = pts[static_cast<std::size_t>(k1)].x - pts[static_cast<std::size_t>(k0)].x;
    const double oy = pts[static_cast<std::size_t>(k1)].y - pts[static_cast<std::size_t>(k0)].y;
    const double sign = (-Fy * ox + Fx * oy) >= 0 ? 1.0 : -1.0;
    const double tx = -Fy * sign, ty = Fx * sign;
    smp.x = mx + sc * x;
    smp.y = my + sc * y;
    smp.theta = std::atan2(-tx, ty);
    smp.kappa = sign * (Fy * Fy * Fxx - 2 * Fx * Fy * Fxy + Fx * Fx * Fyy) / std::pow(g2, 1.5) / sc;
    smp.valid = true;
  }
  return p;
}

}  // namespace

const char* to_string(Model m) {
  switch (m) {
    case Model::tangent: return "tangent";
    case Model::conic: return "conic";
    case Model::interp_polynomial: return "interp_polynomial";
    case Model::cubic_polynomial: return "cubic_polynomial";
    case Model::natural_spline: return "natural_spline";
    case Model::hermite_spline: return "hermite_spline";
    case Model::param_cubic: return "param_cubic";
    case Model::param_natural_spline: return "param_natural_spline";
    case Model::param_hermite_spline: return "param_hermite_spline";
  }
  return "unknown";
}

std::vector<Model> all_models() {
  return {Model::tangent,        Model::conic,       Model::interp_polynomial,    Model::cubic_polynomial,
          Model::natural_spline, Model::hermite_spline, Model::param_cubic, Model::param_natural_spline,
          Model::param_hermite_spline};
}

std::optional<Model> model_from_string(const std::string& name) {
  for (Model m : all_models()) {
    if (name == to_string(m)) return m;
  }
  return std::nullopt;
}

std::vector<Point> extract_row_points(const vision::ImageView& image, const vision::IsefConfig& isef, int row_step,
                                      int v_begin, int v_end) {
  std::vector<Point> pts;
  if (v_end < 0 || v_end > image.height()) v_end = image.height();
  v_begin = std::max(0, v_begin);
  row_step = std::max(1, row_step);
  const double cx = 0.5 * (image.width() - 1), cy = 0.5 * (image.height() - 1);
  std::vector<float> line(static_cast<std::size_t>(image.width()));
  for (int v = v_end - 1; v >= v_begin; --v) {
    if ((v - v_begin) % row_step != 0) continue;
    for (int u = 0; u < image.width(); ++u) line[static_cast<std::size_t>(u)] = image.at(u, v);
    const auto e = vision::locate_edge(line, isef);
    if (!e.ok()) continue;
    pts.push_back({e.edge.position - cx, cy - v});
  }
  return pts;
}

std::vector<double> polyline_arc_length(const std::vector<Point>& points) {
  std::vector<double> s(points.size(), 0.0);
  for (std::size_t i = 1; i < points.size(); ++i) {
    s[i] = s[i - 1] + std::hypot(points[i].x - points[i - 1].x, points[i].y - points[i - 1].y);
  }
  return s;
}

Profile fit_profile(const std::vector<Point>& pts, Model model, const FitOptions& o) {
  const std::vector<double> s = polyline_arc_length(pts);
  const int n = static_cast<int>(pts.size());
  if (model == Model::tangent) return tangent_profile(pts, s, o);
  if (model == Model::conic) return conic_profile(pts, s);

  Profile p{model, std::vector<ProfileSample>(static_cast<std::size_t>(n)), {}};
  for (int k = 0; k < n; ++k) {
    p.samples[static_cast<std::size_t>(k)].index = k;
    p.samples[static_cast<std::size_t>(k)].s = s[static_cast<std::size_t>(k)];
    p.samples[static_cast<std::size_t>(k)].x = pts[static_cast<std::size_t>(k)].x;
    p.samples[static_cast<std::size_t>(k)].y = pts[static_cast<std::size_t>(k)].y;
  }
  std::vector<double> xs(static_cast<std::size_t>(n)), ys(static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k) {
    xs[static_cast<std::size_t>(k)] = pts[static_cast<std::size_t>(k)].x;
    ys[static_cast<std::size_t>(k)] = pts[static_cast<std::size_t>(k)].y;
  }
  const bool parameterised =
      model == Model::param_cubic || model == Model::param_natural_spline || model == Model::param_hermite_spline;
  if (!parameterised) {
    double dir = 1.0;
    if (!strictly_monotonic(ys, dir)) {
      p.note = "y is not strictly monotonic: x(y) models do not apply (use a parameterised model)";
      return p;
    }
    if (model == Model::natural_spline || model == Model::hermite_spline) {
      if (n < 3) return p;
      const KnotDerivatives kd = model == Model::natural_spline ? natural_spline(ys, xs) : hermite_spline(ys, xs);  // (B.9), (B.10)
      for (int k = 0; k < n; ++k) {
        from_graph(kd.d1[static_cast<std::size_t>(k)], kd.d2[static_cast<std::size_t>(k)], dir, p.samples[static_cast<std::size_t>(k)]);
        p.samples[static_cast<std::size_t>(k)].valid = true;
      }
      return p;
    }
    const int w = std::min(o.window, n);
    const int degree = model == Model::interp_polynomial ? w - 1 : 3;  // (B.5) / (B.6)
    if (w < degree + 1 || w < 3) {
      p.note = "window too small for the polynomial";
      return p;
    }
    for (int k = 0; k < n; ++k) {
      double f, df, d2f;
      const int first = window_start(k, w, n);
      if (!local_polynomial(ys, xs, first, w, degree, ys[static_cast<std::size_t>(k)], f, df, d2f)) continue;
      ProfileSample& smp = p.samples[static_cast<std::size_t>(k)];
      smp.x = f;
      from_graph(df, d2f, dir, smp);  // (B.11)
      smp.valid = true;
    }
    return p;
  }
  // Parameterised: w by (B.13) or the index, then ξ(w), η(w). (B.12)
  std::vector<double> wv(static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k) wv[static_cast<std::size_t>(k)] = o.chord_length ? s[static_cast<std::size_t>(k)] : k;
  double dir = 1.0;
  if (!strictly_monotonic(wv, dir)) {
    p.note = "repeated points: the parameter w is not strictly increasing";
    return p;
  }
  if (model == Model::param_cubic) {
    const int w = std::min(o.window, n);
    if (w < 4) {
      p.note = "window too small for the polynomial";
      return p;
    }
    for (int k = 0; k < n; ++k) {
      double fx, dx, d2x, fy, dy, d2y;
      const int first = window_start(k, w, n);
      const double w0 = wv[static_cast<std::size_t>(k)];
      if (!local_polynomial(wv, xs, first, w, 3, w0, fx, dx, d2x) || !local_polynomial(wv, ys, first, w, 3, w0, fy, dy, d2y)) {
        continue;
      }
      ProfileSample& smp = p.samples[static_cast<std::size_t>(k)];
      smp.x = fx;
      smp.y = fy;
      from_parametric(dx, dy, d2x, d2y, smp);  // (B.14)
      smp.valid = true;
    }
    return p;
  }
  if (n < 3) return p;
  const bool natural = model == Model::param_natural_spline;
  const KnotDerivatives kx = natural ? natural_spline(wv, xs) : hermite_spline(wv, xs);
  const KnotDerivatives ky = natural ? natural_spline(wv, ys) : hermite_spline(wv, ys);
  for (int k = 0; k < n; ++k) {
    const auto i = static_cast<std::size_t>(k);
    from_parametric(kx.d1[i], ky.d1[i], kx.d2[i], ky.d2[i], p.samples[i]);  // (B.14)
    p.samples[i].valid = true;
  }
  return p;
}

CircleComparison compare_with_circle(const Profile& p, double cx, double cy, double radius, bool ccw,
                                     int first_index, int last_index) {
  CircleComparison c;
  const double kappa_true = (ccw ? 1.0 : -1.0) / radius;
  double sp = 0, st = 0, sk = 0, mk = 0;
  for (const ProfileSample& s : p.samples) {
    if (!s.valid || s.index < first_index || s.index > last_index) continue;
    ++c.valid;
    const double phi = std::atan2(s.y - cy, s.x - cx);
    const double dr = std::hypot(s.x - cx, s.y - cy) - radius;
    const double theta_true = ccw ? phi : phi + kPi;
    const double dt = vision::wrap_angle(s.theta - theta_true);
    const double dk = (s.kappa - kappa_true) / std::fabs(kappa_true);
    sp += dr * dr;
    st += dt * dt;
    sk += dk * dk;
    mk += s.kappa;
  }
  if (c.valid > 0) {
    c.position_rms = std::sqrt(sp / c.valid);
    c.theta_rms = std::sqrt(st / c.valid);
    c.kappa_rel_rms = std::sqrt(sk / c.valid);
    c.kappa_mean = mk / c.valid;
  }
  return c;
}

KappaStats kappa_stats(const Profile& p) {
  KappaStats k;
  double s = 0, s2 = 0;
  for (const ProfileSample& q : p.samples) {
    if (!q.valid) continue;
    ++k.valid;
    s += q.kappa;
    s2 += q.kappa * q.kappa;
  }
  if (k.valid > 0) {
    k.mean = s / k.valid;
    k.stddev = std::sqrt(std::max(0.0, s2 / k.valid - k.mean * k.mean));
  }
  return k;
}

}  // namespace visforce::contour_fit
