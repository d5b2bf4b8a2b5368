// The E.1 sine edge against the implementation it replaced (kept here verbatim as the
// reference, libm sin/cos at every Newton iteration and 8-point Gauss-Legendre arc lengths):
// the warm-started Newton with rotated sines and the Chebyshev arc-length cells must give the
// same feet, distances, normals, curvatures and arc lengths within 1e-9 mm on random queries.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "core/units.hpp"
#include "plant/contour.hpp"
#include "plant/quadrature.hpp"
#include "plant/workpieces.hpp"

namespace visforce::emu {
namespace {

// The SineOffsetSegment of commit 197df4f.
class ReferenceSine final : public Segment {
 public:
  ReferenceSine(double amplitude, double period, double tool_radius, double x0, double x1)
      : a_(amplitude), k_(kTwoPi / period), r_(tool_radius), x0_(x0), x1_(x1) {
    const double kappa_max = a_ * k_ * k_;
    reach_ = kappa_max > 0.0 ? 1.0 / kappa_max : std::numeric_limits<double>::infinity();
    const int cells = std::max(1, static_cast<int>(std::ceil((x1 - x0) / (period / 64.0))));
    cell_w_ = (x1 - x0) / cells;
    cell_s_.resize(static_cast<std::size_t>(cells) + 1);
    cell_s_[0] = 0.0;
    auto speed = [this](double x) {
      const double slope = a_ * k_ * std::cos(k_ * x);
      return std::sqrt(1.0 + slope * slope);
    };
    for (int i = 0; i < cells; ++i) {
      const double a = x0 + i * cell_w_;
      cell_s_[static_cast<std::size_t>(i) + 1] = cell_s_[static_cast<std::size_t>(i)] + gauss_legendre8(speed, a, a + cell_w_);
    }
    length_ = arc_of_param(x1_);
  }
  double length() const override { return length_; }
  double param_begin() const override { return x0_; }
  double param_end() const override { return x1_; }
  void eval(double x, Vec2& p, Vec2& t, double& curvature) const override {
    x = std::clamp(x, x0_, x1_);
    const double sn = std::sin(k_ * x), cs = std::cos(k_ * x);
    const double slope = a_ * k_ * cs;
    const double w = std::sqrt(1.0 + slope * slope);
    t = Vec2(1.0, slope) / w;
    const Vec2 n_left(-t.y(), t.x());
    p = Vec2(x, a_ * sn) + r_ * n_left;
    const double kc = -a_ * k_ * k_ * sn / (w * w * w);
    curvature = kc / (1.0 - r_ * kc);
  }
  double arc_of_param(double x) const override {
    x = std::clamp(x, x0_, x1_);
    const double theta = std::atan(a_ * k_ * std::cos(k_ * x));
    const double theta0 = std::atan(a_ * k_ * std::cos(k_ * x0_));
    return path_arc(x) - r_ * (theta - theta0);
  }
  double param_of_arc(double) const override { return 0.0; }
  Foot foot(const Vec2& q, double hint) const override {
    if (std::isfinite(hint)) {
      const double h = std::clamp(hint, x0_, x1_);
      const double win = 0.25 / k_ * kTwoPi;
      bool ok;
      const double x = newton_foot(q, h, std::max(x0_, h - win), std::min(x1_, h + win), ok);
      if (ok && x > x0_ && x < x1_) {
        const Foot f = foot_at(q, x);
        const Vec2 path = f.p - r_ * Vec2(-f.t.y(), f.t.x());
        if ((q - path).norm() < 0.999 * reach_) return f;
      }
    }
    const double xc = std::clamp(q.x(), x0_, x1_);
    const double d0 = (q - Vec2(xc, a_ * std::sin(k_ * xc))).norm();
    const double lo = std::max(x0_, q.x() - d0), hi = std::min(x1_, q.x() + d0);
    const double period = kTwoPi / k_;
    const int n = std::clamp(static_cast<int>(std::ceil((hi - lo) / (period / 48.0))), 1, 4096);
    const double step = (hi - lo) / n;
    double best_x = xc, best = std::numeric_limits<double>::infinity();
    for (int i = 0; i <= n; ++i) {
      const double x = lo + i * step;
      const double d = (q - Vec2(x, a_ * std::sin(k_ * x))).squaredNorm();
      if (d < best) {
        best = d;
        best_x = x;
      }
    }
    bool ok;
    const double x = newton_foot(q, best_x, std::max(x0_, best_x - step), std::min(x1_, best_x + step), ok);
    const Foot fx = foot_at(q, x), fa = foot_at(q, x0_), fb = foot_at(q, x1_);
    if (fa.dist2 < fx.dist2 && fa.dist2 <= fb.dist2) return fa;
    if (fb.dist2 < fx.dist2) return fb;
    return fx;
  }
  void bounds(Vec2& lo, Vec2& hi) const override {
    lo = Vec2(x0_ - r_, -a_);
    hi = Vec2(x1_ + r_, a_ + r_);
  }

 private:
  double path_arc(double x) const {
    x = std::clamp(x, x0_, x1_);
    const std::size_t cells = cell_s_.size() - 1;
    std::size_t i = static_cast<std::size_t>(std::floor((x - x0_) / cell_w_));
    if (i >= cells) i = cells - 1;
    const double a = x0_ + static_cast<double>(i) * cell_w_;
    auto speed = [this](double xx) {
      const double slope = a_ * k_ * std::cos(k_ * xx);
      return std::sqrt(1.0 + slope * slope);
    };
    return cell_s_[i] + gauss_legendre8(speed, a, x);
  }
  double newton_foot(const Vec2& q, double x, double lo, double hi, bool& ok) const {
    ok = false;
    for (int it = 0; it < 50; ++it) {
      const double sn = std::sin(k_ * x), cs = std::cos(k_ * x);
      const double dy = a_ * sn - q.y();
      const double slope = a_ * k_ * cs;
      const double g1 = (x - q.x()) + dy * slope;
      const double g2 = 1.0 + slope * slope - dy * a_ * k_ * k_ * sn;
      if (g1 > 0.0) hi = std::min(hi, x);
      if (g1 < 0.0) lo = std::max(lo, x);
      double xn = g2 > 0.0 ? x - g1 / g2 : 0.5 * (lo + hi);
      if (!(xn >= lo && xn <= hi)) xn = 0.5 * (lo + hi);
      const double step = std::abs(xn - x);
      x = xn;
      if (step < 1e-6 || hi - lo < 1e-12 * (1.0 + std::abs(x))) {
        ok = true;
        break;
      }
    }
    return x;
  }
  Foot foot_at(const Vec2& q, double x) const { return foot_at_param(q, std::clamp(x, x0_, x1_)); }

  double a_, k_, r_, x0_, x1_;
  double length_ = 0.0, reach_ = 0.0;
  std::vector<double> cell_s_;
  double cell_w_ = 0.0;
};

// The E.1 plate with either sine (sine_plate_e1's outline).
Contour plate(bool reference) {
  const SinePlateParams p;
  std::unique_ptr<Segment> sine;
  if (reference) {
    sine = std::make_unique<ReferenceSine>(p.amplitude, p.period, p.tool_radius, p.x0, p.x1);
  } else {
    sine = std::make_unique<SineOffsetSegment>(p.amplitude, p.period, p.tool_radius, p.x0, p.x1);
  }
  Vec2 e0, e1, t;
  double k;
  sine->eval(p.x0, e0, t, k);
  sine->eval(p.x1, e1, t, k);
  const double top = p.amplitude + p.tool_radius + p.depth;
  OutlineBuilder b(e0, std::atan2(t.y(), t.x()));
  b.add(std::move(sine));
  b.line_to(Vec2(e1.x(), top)).line_to(Vec2(e0.x(), top));
  return b.close();
}

void expect_same(const ContourPoint& a, const ContourPoint& b, const Vec2& q) {
  constexpr double kTol = 1e-9;  // mm (and rad, 1/mm)
  EXPECT_NEAR(a.distance, b.distance, kTol) << q.transpose();
  EXPECT_LT((a.point - b.point).norm(), kTol) << q.transpose();
  EXPECT_LT((a.normal - b.normal).norm(), kTol) << q.transpose();
  EXPECT_LT((a.tangent - b.tangent).norm(), kTol) << q.transpose();
  EXPECT_NEAR(a.s, b.s, kTol) << q.transpose();
  EXPECT_NEAR(a.theta, b.theta, kTol) << q.transpose();
  if (a.vertex != b.vertex) {
    // A foot within rounding of a segment's end: one answer reports the vertex, the other the
    // smooth end next to it (same point and normal, checked above).
    return;
  }
  EXPECT_EQ(a.segment, b.segment) << q.transpose();
  if (std::isfinite(a.curvature) || std::isfinite(b.curvature)) {
    EXPECT_NEAR(a.curvature, b.curvature, kTol) << q.transpose();
  }
}

TEST(SineReference, ArcLengthWithinRounding) {
  const SinePlateParams p;
  const ReferenceSine ref(p.amplitude, p.period, p.tool_radius, p.x0, p.x1);
  const SineOffsetSegment fast(p.amplitude, p.period, p.tool_radius, p.x0, p.x1);
  EXPECT_NEAR(fast.length(), ref.length(), 1e-12);
  double worst = 0.0;
  for (int i = 0; i <= 200000; ++i) {
    const double x = p.x0 + (p.x1 - p.x0) * i / 200000.0;
    worst = std::max(worst, std::abs(fast.arc_of_param(x) - ref.arc_of_param(x)));
    EXPECT_DOUBLE_EQ(fast.arc_of_param_quadrature(x), ref.arc_of_param(x));
  }
  EXPECT_LT(worst, 1e-11) << "worst arc-length difference " << worst << " mm";
  for (double u = 0.0; u < fast.length(); u += 3.7) {
    EXPECT_NEAR(ref.arc_of_param(fast.param_of_arc(u)), u, 1e-10);
  }
}

TEST(SineReference, ClosestPointsOnRandomQueries) {
  const Contour ref = plate(true), fast = plate(false);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> ux(-200.0, 500.0), uy(-110.0, 260.0), near(-30.0, 30.0);
  // Anywhere in and around the plate, without hints.
  for (int i = 0; i < 20000; ++i) {
    const Vec2 q(ux(rng), uy(rng));
    expect_same(fast.closest(q), ref.closest(q), q);
  }
  // Walks along the edge with hints, as the contact and the renderer query: the tool centre
  // path ±30 mm, 0.05 mm apart.
  ClosestHint hf, hr;
  const SinePlateParams p;
  const double k = kTwoPi / p.period;
  for (double x = p.x0 - 20.0; x < p.x1 + 20.0; x += 0.05) {
    const double off = 12.0 * std::sin(0.013 * x) + 0.5 * near(rng) / 30.0;
    const double slope = p.amplitude * k * std::cos(k * x);
    const Vec2 n_left = Vec2(-slope, 1.0).normalized();
    const Vec2 q = Vec2(x, p.amplitude * std::sin(k * x)) + off * n_left;
    ClosestHint h_before = hf;
    const ContourPoint a = fast.closest(q, &hf), b = ref.closest(q, &hr);
    expect_same(a, b, q);
    ContourPoint c = fast.closest_point(q, &h_before);
    fast.complete(c);
    EXPECT_EQ(c.s, a.s);
    EXPECT_EQ(c.distance, a.distance);
    if (HasFailure()) break;
  }
}

}  // namespace
}  // namespace visforce::emu
