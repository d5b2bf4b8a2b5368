#include "plant/contour.hpp"

#include <algorithm>
#include <array>
#include <stdexcept>
#include <string>

#include "core/units.hpp"
#include "plant/quadrature.hpp"

namespace visforce::emu {

namespace {

constexpr double kJoinTolerance = 1e-6;  // mm

double wrap_0_2pi(double a) {
  a = std::fmod(a, kTwoPi);
  return a < 0.0 ? a + kTwoPi : a;
}

Vec2 right_normal(const Vec2& t) { return Vec2(t.y(), -t.x()); }

}  // namespace

// ---- Contour -------------------------------------------------------------------------------

Contour::Contour(std::vector<std::unique_ptr<Segment>> segments) {
  for (auto& seg : segments) segments_.push_back(std::move(seg));
  if (segments_.empty()) throw std::invalid_argument("Contour: no segments");
  const std::size_t n = segments_.size();
  starts_.resize(n);
  turns_.resize(n);
  seg_lo_.resize(n);
  seg_hi_.resize(n);
  double s = 0.0;
  lo_ = Vec2::Constant(std::numeric_limits<double>::infinity());
  hi_ = -lo_;
  for (std::size_t i = 0; i < n; ++i) {
    const Segment& seg = *segments_[i];
    if (!(seg.length() > 0.0)) throw std::invalid_argument("Contour: segment of zero length");
    starts_[i] = s;
    s += seg.length();
    seg.bounds(seg_lo_[i], seg_hi_[i]);
    lo_ = lo_.cwiseMin(seg_lo_[i]);
    hi_ = hi_.cwiseMax(seg_hi_[i]);
    const Segment& prev = *segments_[(i + n - 1) % n];
    Vec2 p_end, t_end, p_start, t_start;
    double k;
    prev.eval(prev.param_end(), p_end, t_end, k);
    seg.eval(seg.param_begin(), p_start, t_start, k);
    if ((p_end - p_start).norm() > kJoinTolerance) {
      throw std::invalid_argument("Contour: segment " + std::to_string(i) +
                                  " does not start where the previous one ends (gap " +
                                  std::to_string((p_end - p_start).norm()) + " mm)");
    }
    const double turn = std::atan2(t_end.x() * t_start.y() - t_end.y() * t_start.x(),
                                   t_end.dot(t_start));
    turns_[i] = std::abs(turn) < kSmoothJointTolerance ? 0.0 : turn;
  }
  total_length_ = s;
}

Contour::Nearest Contour::nearest(const Vec2& q, ClosestHint* hint) const {
  Nearest best{-1, {}};
  best.foot.dist2 = std::numeric_limits<double>::infinity();
  const int n = segment_count();
  auto try_segment = [&](int i, double h) {
    const std::size_t k = static_cast<std::size_t>(i);
    const Vec2 gap = (seg_lo_[k] - q).cwiseMax(q - seg_hi_[k]).cwiseMax(Vec2::Zero());
    if (gap.squaredNorm() >= best.foot.dist2) return;
    const Segment::Foot f = segments_[k]->foot(q, h);
    if (f.dist2 < best.foot.dist2) best = Nearest{i, f};
  };
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const int first = (hint != nullptr && hint->segment >= 0 && hint->segment < n) ? hint->segment : -1;
  if (first >= 0) try_segment(first, hint->param);
  for (int i = 0; i < n; ++i) {
    if (i != first) try_segment(i, nan);
  }
  if (hint != nullptr) {
    hint->segment = best.segment;
    hint->param = best.foot.param;
  }
  return best;
}

bool Contour::other_segment_within(const Vec2& q, int segment, double d) const {
  for (std::size_t k = 0; k < segments_.size(); ++k) {
    if (static_cast<int>(k) == segment) continue;
    const Vec2 gap = (seg_lo_[k] - q).cwiseMax(q - seg_hi_[k]).cwiseMax(Vec2::Zero());
    if (gap.squaredNorm() < d * d) return true;
  }
  return false;
}

double Contour::sign_and_normal(const Vec2& q, const Nearest& f, Vec2& normal, bool& vertex,
                                int& vertex_segment) const {
  const int n = segment_count();
  const Segment& seg = *segments_[static_cast<std::size_t>(f.segment)];
  const Vec2& p = f.foot.p;
  const Vec2& t = f.foot.t;
  vertex = false;
  vertex_segment = f.segment;
  if (f.foot.param <= seg.param_begin() && turns_[static_cast<std::size_t>(f.segment)] != 0.0) {
    vertex = true;
  } else if (f.foot.param >= seg.param_end() &&
             turns_[static_cast<std::size_t>((f.segment + 1) % n)] != 0.0) {
    vertex = true;
    vertex_segment = (f.segment + 1) % n;
  }
  const double dist = std::sqrt(f.foot.dist2);
  const Vec2 diff = q - p;
  if (!vertex) {
    normal = right_normal(t);
    return diff.dot(normal) >= 0.0 ? dist : -dist;
  }
  // Vertex: the sign comes from the pseudo-normal (sum of the two one-sided normals); the
  // gradient of the distance points along q - v.
  Vec2 pa, pseudo;
  corner_vertex(vertex_segment, pa, pseudo);
  const double sign = diff.dot(pseudo) >= 0.0 ? 1.0 : -1.0;
  if (dist > 0.0) {
    normal = sign * diff / dist;
  } else {
    normal = pseudo.normalized();
  }
  return sign * dist;
}

void Contour::corner_vertex(int i, Vec2& point, Vec2& pseudo_normal) const {
  const int n = segment_count();
  const Segment& before = *segments_[static_cast<std::size_t>((i + n - 1) % n)];
  const Segment& after = *segments_[static_cast<std::size_t>(i)];
  Vec2 pb, tb, ta;
  double k;
  before.eval(before.param_end(), pb, tb, k);
  after.eval(after.param_begin(), point, ta, k);
  pseudo_normal = right_normal(tb) + right_normal(ta);
  if (pseudo_normal.squaredNorm() < 1e-24) pseudo_normal = right_normal(ta);
}

double Contour::signed_distance(const Vec2& q, ClosestHint* hint, Vec2* gradient) const {
  const Nearest f = nearest(q, hint);
  Vec2 normal;
  bool vertex;
  int vseg;
  const double d = sign_and_normal(q, f, normal, vertex, vseg);
  if (gradient != nullptr) *gradient = normal;
  return d;
}

ContourPoint Contour::closest_point(const Vec2& q, ClosestHint* hint) const {
  const Nearest f = nearest(q, hint);
  ContourPoint cp;
  cp.point = f.foot.p;
  cp.tangent = f.foot.t;
  cp.curvature = f.foot.curvature;
  cp.param = f.foot.param;
  int vseg;
  cp.distance = sign_and_normal(q, f, cp.normal, cp.vertex, vseg);
  cp.segment = f.segment;
  if (cp.vertex) {
    cp.segment = vseg;
    cp.param = segments_[static_cast<std::size_t>(vseg)]->param_begin();
    cp.tangent = Vec2(-cp.normal.y(), cp.normal.x());
    cp.curvature = turns_[static_cast<std::size_t>(vseg)] > 0.0
                       ? std::numeric_limits<double>::infinity()
                       : -std::numeric_limits<double>::infinity();
  }
  cp.s = cp.theta = std::numeric_limits<double>::quiet_NaN();
  return cp;
}

void Contour::complete(ContourPoint& cp) const {
  const std::size_t i = static_cast<std::size_t>(cp.segment);
  cp.s = cp.vertex ? starts_[i] : starts_[i] + segments_[i]->arc_of_param(cp.param);
  cp.theta = std::atan2(cp.tangent.y(), cp.tangent.x());
}

ContourPoint Contour::closest(const Vec2& q, ClosestHint* hint) const {
  ContourPoint cp = closest_point(q, hint);
  complete(cp);
  return cp;
}

ContourPoint Contour::at_arc_length(double s) const {
  s = std::fmod(s, total_length_);
  if (s < 0.0) s += total_length_;
  const auto it = std::upper_bound(starts_.begin(), starts_.end(), s);
  const std::size_t i = static_cast<std::size_t>(std::max<std::ptrdiff_t>(0, (it - starts_.begin()) - 1));
  const Segment& seg = *segments_[i];
  ContourPoint cp;
  cp.param = seg.param_of_arc(s - starts_[i]);
  seg.eval(cp.param, cp.point, cp.tangent, cp.curvature);
  cp.normal = right_normal(cp.tangent);
  cp.s = s;
  cp.theta = std::atan2(cp.tangent.y(), cp.tangent.x());
  cp.segment = static_cast<int>(i);
  cp.vertex = (s == starts_[i]) && turns_[i] != 0.0;
  return cp;
}

// ---- LineSegment ---------------------------------------------------------------------------

LineSegment::LineSegment(const Vec2& a, const Vec2& b) : a_(a), length_((b - a).norm()) {
  if (!(length_ > 0.0)) throw std::invalid_argument("LineSegment: zero length");
  dir_ = (b - a) / length_;
}

void LineSegment::eval(double tau, Vec2& p, Vec2& t, double& curvature) const {
  tau = std::clamp(tau, 0.0, length_);
  p = a_ + tau * dir_;
  t = dir_;
  curvature = 0.0;
}

Segment::Foot LineSegment::foot(const Vec2& q, double /*hint*/) const {
  Foot f;
  f.param = std::clamp((q - a_).dot(dir_), 0.0, length_);
  f.p = a_ + f.param * dir_;
  f.t = dir_;
  f.dist2 = (q - f.p).squaredNorm();
  return f;
}

void LineSegment::bounds(Vec2& lo, Vec2& hi) const {
  const Vec2 b = a_ + length_ * dir_;
  lo = a_.cwiseMin(b);
  hi = a_.cwiseMax(b);
}

// ---- ArcSegment ----------------------------------------------------------------------------

ArcSegment::ArcSegment(const Vec2& centre, double radius, double phi0, double sweep)
    : centre_(centre), radius_(radius), phi0_(phi0), sweep_(sweep), sign_(sweep >= 0 ? 1.0 : -1.0) {
  if (!(radius > 0.0) || sweep == 0.0 || std::abs(sweep) > kTwoPi + 1e-12) {
    throw std::invalid_argument("ArcSegment: need radius > 0 and 0 < |sweep| <= 2π");
  }
}

void ArcSegment::eval(double tau, Vec2& p, Vec2& t, double& curvature) const {
  tau = std::clamp(tau, 0.0, length());
  const double phi = phi0_ + sign_ * tau / radius_;
  const double c = std::cos(phi), s = std::sin(phi);
  p = centre_ + radius_ * Vec2(c, s);
  t = sign_ * Vec2(-s, c);
  curvature = sign_ / radius_;
}

Segment::Foot ArcSegment::foot(const Vec2& q, double /*hint*/) const {
  Foot f;
  const Vec2 d = q - centre_;
  const double rq = d.norm();
  const double sweep = std::abs(sweep_);
  f.param = 0.0;
  bool inside_sweep = false;
  if (rq > 0.0) {
    const double delta = wrap_0_2pi(sign_ * (std::atan2(d.y(), d.x()) - phi0_));
    if (delta <= sweep) {
      f.param = delta * radius_;
      inside_sweep = true;
    }
  }
  if (!inside_sweep) {
    // Outside the sweep (or at the centre): the nearer end point.
    Vec2 p0, p1, t;
    double k;
    eval(0.0, p0, t, k);
    eval(length(), p1, t, k);
    f.param = (q - p0).squaredNorm() <= (q - p1).squaredNorm() ? 0.0 : length();
  }
  eval(f.param, f.p, f.t, f.curvature);
  f.dist2 = (q - f.p).squaredNorm();
  return f;
}

void ArcSegment::bounds(Vec2& lo, Vec2& hi) const {
  Vec2 p, t;
  double k;
  eval(0.0, p, t, k);
  lo = hi = p;
  eval(length(), p, t, k);
  lo = lo.cwiseMin(p);
  hi = hi.cwiseMax(p);
  for (int quadrant = 0; quadrant < 4; ++quadrant) {
    const double ang = quadrant * 0.5 * kPi;
    if (wrap_0_2pi(sign_ * (ang - phi0_)) <= std::abs(sweep_)) {
      p = centre_ + radius_ * Vec2(std::cos(ang), std::sin(ang));
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
  }
}

// ---- SineOffsetSegment ---------------------------------------------------------------------

namespace {

// sin and cos of a + d from those of a (sn, cs), for |d| <= kSineSmallTurn: Taylor series to
// d^9 and d^10 (truncation below 1e-22), fewer terms for tiny d, so that Newton's small steps
// need no libm call.
constexpr double kSineSmallTurn = 0.05;  // rad
void sine_rotate_small(double d, double& sn, double& cs) {
  const double d2 = d * d;
  double sd, cd1;  // sin d, cos d − 1
  if (std::abs(d) <= 2e-3) {  // Newton's last steps: to d^5 and d^6 (truncation below 1e-22)
    sd = d * (1.0 - d2 * (1.0 / 6.0) * (1.0 - d2 * (1.0 / 20.0)));
    cd1 = -d2 * 0.5 * (1.0 - d2 * (1.0 / 12.0) * (1.0 - d2 * (1.0 / 30.0)));
  } else {
    sd = d * (1.0 - d2 * (1.0 / 6.0) * (1.0 - d2 * (1.0 / 20.0) * (1.0 - d2 * (1.0 / 42.0) * (1.0 - d2 * (1.0 / 72.0)))));
    cd1 = -d2 * 0.5 * (1.0 - d2 * (1.0 / 12.0) * (1.0 - d2 * (1.0 / 30.0) * (1.0 - d2 * (1.0 / 56.0) * (1.0 - d2 * (1.0 / 90.0)))));
  }
  const double s = sn + (sn * cd1 + cs * sd);
  cs = cs + (cs * cd1 - sn * sd);
  sn = s;
}

}  // namespace

SineOffsetSegment::SineOffsetSegment(double amplitude, double period, double tool_radius,
                                     double x0, double x1)
    : a_(amplitude), k_(kTwoPi / period), r_(tool_radius), x0_(x0), x1_(x1) {
  if (!(period > 0.0) || !(x1 > x0) || amplitude < 0.0 || tool_radius < 0.0) {
    throw std::invalid_argument("SineOffsetSegment: bad parameters");
  }
  const double kappa_max = a_ * k_ * k_;  // at the extremes of the sine, where c' = (1, 0)
  if (r_ * kappa_max >= 1.0) {
    throw std::invalid_argument("SineOffsetSegment: tool radius exceeds the path's radius of curvature");
  }
  reach_ = kappa_max > 0.0 ? 1.0 / kappa_max : std::numeric_limits<double>::infinity();
  theta0_ = std::atan(a_ * k_ * std::cos(k_ * x0_));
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
    cell_s_[static_cast<std::size_t>(i) + 1] =
        cell_s_[static_cast<std::size_t>(i)] + gauss_legendre8(speed, a, a + cell_w_);
  }
  length_ = arc_of_param_quadrature(x1_);
  // Chebyshev interpolation of the edge arc length on cells of P/128: the arc length is
  // analytic with its nearest complex singularity about 0.6 rad (in k·x) off the real axis, so
  // 12 coefficients on a cell of 0.05 rad half-width leave an error far below rounding.
  const int arc_cells = std::max(1, static_cast<int>(std::ceil((x1 - x0) / (period / 128.0))));
  arc_w_ = (x1 - x0) / arc_cells;
  arc_base_.resize(static_cast<std::size_t>(arc_cells));
  arc_coef_.resize(static_cast<std::size_t>(arc_cells) * kArcCoefficients);
  constexpr int N = kArcCoefficients;
  for (int i = 0; i < arc_cells; ++i) {
    const double a = x0 + i * arc_w_;
    const double base = arc_of_param_quadrature(a);
    arc_base_[static_cast<std::size_t>(i)] = base;
    std::array<double, N> f{};
    for (int m = 0; m < N; ++m) {
      const double t = std::cos(kPi * (m + 0.5) / N);
      f[static_cast<std::size_t>(m)] = arc_of_param_quadrature(a + 0.5 * (t + 1.0) * arc_w_) - base;
    }
    for (int j = 0; j < N; ++j) {
      double c = 0.0;
      for (int m = 0; m < N; ++m) c += f[static_cast<std::size_t>(m)] * std::cos(kPi * j * (m + 0.5) / N);
      arc_coef_[static_cast<std::size_t>(i * N + j)] = (j == 0 ? 1.0 : 2.0) * c / N;
    }
  }
  const int trig_cells = std::max(1, static_cast<int>(std::ceil((x1 - x0) / (period / 256.0))));
  trig_w_ = (x1 - x0) / trig_cells;
  for (int j = 0; j <= trig_cells; ++j) {
    trig_sn_.push_back(std::sin(k_ * (x0 + j * trig_w_)));
    trig_cs_.push_back(std::cos(k_ * (x0 + j * trig_w_)));
  }
  eval(x0_, end0_.p, end0_.t, end0_.curvature);
  end0_.param = x0_;
  eval(x1_, end1_.p, end1_.t, end1_.curvature);
  end1_.param = x1_;
}

Vec2 SineOffsetSegment::path_point(double x) const { return Vec2(x, a_ * std::sin(k_ * x)); }

double SineOffsetSegment::path_curvature(double x) const {
  const double slope = a_ * k_ * std::cos(k_ * x);
  const double w2 = 1.0 + slope * slope;
  return -a_ * k_ * k_ * std::sin(k_ * x) / (w2 * std::sqrt(w2));
}

void SineOffsetSegment::eval_trig(double x, double sn, double cs, Vec2& p, Vec2& t,
                                  double& curvature) const {
  const double slope = a_ * k_ * cs;
  const double w = std::sqrt(1.0 + slope * slope);
  t = Vec2(1.0, slope) / w;
  const Vec2 n_left(-t.y(), t.x());
  p = Vec2(x, a_ * sn) + r_ * n_left;
  const double kc = -a_ * k_ * k_ * sn / (w * w * w);
  curvature = kc / (1.0 - r_ * kc);  // offset of a curve towards its centre of curvature
}

void SineOffsetSegment::eval(double x, Vec2& p, Vec2& t, double& curvature) const {
  x = std::clamp(x, x0_, x1_);
  eval_trig(x, std::sin(k_ * x), std::cos(k_ * x), p, t, curvature);
}

double SineOffsetSegment::path_arc(double x) const {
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

double SineOffsetSegment::arc_of_param_quadrature(double x) const {
  x = std::clamp(x, x0_, x1_);
  // ds_e = ds_c - r dθ: the edge is shorter than the path where the path turns left.
  const double theta = std::atan(a_ * k_ * std::cos(k_ * x));
  return path_arc(x) - r_ * (theta - theta0_);
}

double SineOffsetSegment::arc_of_param(double x) const {
  x = std::clamp(x, x0_, x1_);
  const std::size_t cells = arc_base_.size();
  std::size_t i = static_cast<std::size_t>((x - x0_) / arc_w_);
  if (i >= cells) i = cells - 1;
  const double t = 2.0 * (x - (x0_ + static_cast<double>(i) * arc_w_)) / arc_w_ - 1.0;
  // Clenshaw's recurrence for Σ c_j T_j(t).
  const double* c = &arc_coef_[i * kArcCoefficients];
  double b1 = 0.0, b2 = 0.0;
  for (int j = kArcCoefficients - 1; j >= 1; --j) {
    const double b0 = 2.0 * t * b1 - b2 + c[j];
    b2 = b1;
    b1 = b0;
  }
  return arc_base_[i] + (t * b1 - b2 + c[0]);
}

double SineOffsetSegment::param_of_arc(double u) const {
  u = std::clamp(u, 0.0, length_);
  double x = x0_ + (x1_ - x0_) * u / length_;
  for (int it = 0; it < 60; ++it) {
    const double slope = a_ * k_ * std::cos(k_ * x);
    const double w = std::sqrt(1.0 + slope * slope);
    const double speed = w * (1.0 - r_ * path_curvature(x));
    const double dx = (u - arc_of_param(x)) / speed;
    x = std::clamp(x + dx, x0_, x1_);
    if (std::abs(dx) < 1e-13 * (1.0 + std::abs(x))) break;
  }
  return x;
}

// Safeguarded Halley iteration for the foot of q on the path c within [lo, hi]: the root of
// g1 = (c − q)·c', with g2 = c'·c' + (c − q)·c'' and g3 = 3 c'·c'' + (c − q)·c''' (cubic
// convergence: from the previous step's foot, a first step of 0.05 mm leaves ~1e-6 mm, the
// next ~1e-18 mm).
double SineOffsetSegment::newton_foot(const Vec2& q, double x, double lo, double hi, bool& ok,
                                      double& sn, double& cs) const {
  ok = false;
  const double ak = a_ * k_, ak2 = ak * k_, ak3 = ak2 * k_;
  for (int it = 0; it < 50; ++it) {
    const double dy = a_ * sn - q.y();
    const double slope = ak * cs;   // c'_y
    const double bend = -ak2 * sn;  // c''_y
    const double g1 = (x - q.x()) + dy * slope;
    const double g2 = 1.0 + slope * slope + dy * bend;
    const double g3 = 3.0 * slope * bend - dy * ak3 * cs;
    if (g1 > 0.0) hi = std::min(hi, x);
    if (g1 < 0.0) lo = std::max(lo, x);
    const double den = 2.0 * g2 * g2 - g1 * g3;
    double xn = g2 > 0.0 && den > 0.0 ? x - 2.0 * g1 * g2 / den : 0.5 * (lo + hi);
    bool halley = g2 > 0.0 && den > 0.0;
    if (!(xn >= lo && xn <= hi)) {  // safeguard: bisect the bracket
      xn = 0.5 * (lo + hi);
      halley = false;
    }
    const double step = std::abs(xn - x);
    const double turn = k_ * (xn - x);
    if (std::abs(turn) <= kSineSmallTurn) {
      sine_rotate_small(turn, sn, cs);
    } else {
      trig(xn, sn, cs);
    }
    x = xn;
    // After a Halley step below 1e-4 mm the error is ~ step³/R², far below 1e-10 mm (R >= 17 mm
    // here); after a bisection only a step below 1e-10 mm (or a closed bracket) will do.
    if (step < (halley ? 1e-4 : 1e-10) || hi - lo < 1e-12 * (1.0 + std::abs(x))) {
      ok = true;
      break;
    }
  }
  return x;
}

void SineOffsetSegment::trig(double x, double& sn, double& cs) const {
  // The nearest table point x_j, then a rotation by k·(x − x_j), |k·(x − x_j)| <= π/256.
  const double u = std::clamp((x - x0_) / trig_w_, 0.0, static_cast<double>(trig_sn_.size() - 1));
  const std::size_t j = static_cast<std::size_t>(u + 0.5);
  const double d = k_ * (x - (x0_ + static_cast<double>(j) * trig_w_));
  if (!(std::abs(d) <= kSineSmallTurn)) {  // x outside the segment
    sn = std::sin(k_ * x);
    cs = std::cos(k_ * x);
    return;
  }
  sn = trig_sn_[j];
  cs = trig_cs_[j];
  sine_rotate_small(d, sn, cs);
}

Segment::Foot SineOffsetSegment::foot_trig(const Vec2& q, double x, double sn, double cs) const {
  Foot f;
  f.param = x;
  eval_trig(x, sn, cs, f.p, f.t, f.curvature);
  f.dist2 = (q - f.p).squaredNorm();
  return f;
}

Segment::Foot SineOffsetSegment::foot(const Vec2& q, double hint) const {
  // Warm start from the previous answer: accepted when the converged foot lies within the
  // path's reach (where the foot is unique), else the global search below decides.
  if (std::isfinite(hint)) {
    const double h = std::clamp(hint, x0_, x1_);
    const double win = 0.25 / k_ * kTwoPi;  // a quarter period either side
    double sn, cs;
    trig(h, sn, cs);
    bool ok;
    const double x = newton_foot(q, h, std::max(x0_, h - win), std::min(x1_, h + win), ok, sn, cs);
    if (ok && x > x0_ && x < x1_ && (q - Vec2(x, a_ * sn)).norm() < 0.999 * reach_) {
      return foot_trig(q, x, sn, cs);
    }
  }
  // Global: the foot lies within D0 = |q - c(clamp(q.x))| of q.x; sample that interval, then
  // refine the best sample. The samples' sines by rotation (the recurrence's rounding, ~n ulp,
  // only matters for the choice between two samples equally near).
  const double xc = std::clamp(q.x(), x0_, x1_);
  const double d0 = (q - path_point(xc)).norm();
  const double lo = std::max(x0_, q.x() - d0), hi = std::min(x1_, q.x() + d0);
  const double period = kTwoPi / k_;
  const int n = std::clamp(static_cast<int>(std::ceil((hi - lo) / (period / 48.0))), 1, 4096);
  const double step = (hi - lo) / n;
  double best_x = xc, best = std::numeric_limits<double>::infinity();
  {
    double sn, cs;
    trig(lo, sn, cs);
    const double sd = std::sin(k_ * step), cd = std::cos(k_ * step);
    for (int i = 0; i <= n; ++i) {
      const double x = lo + i * step;
      const double d = (q - Vec2(x, a_ * sn)).squaredNorm();
      if (d < best) {
        best = d;
        best_x = x;
      }
      const double s_next = sn * cd + cs * sd;
      cs = cs * cd - sn * sd;
      sn = s_next;
    }
  }
  double sn, cs;
  trig(best_x, sn, cs);
  bool ok;
  const double x = newton_foot(q, best_x, std::max(x0_, best_x - step),
                               std::min(x1_, best_x + step), ok, sn, cs);
  // The ends of the segment are candidates too (the foot may be clamped).
  const Foot fx = foot_trig(q, x, sn, cs);
  Foot fa = end0_, fb = end1_;
  fa.dist2 = (q - fa.p).squaredNorm();
  fb.dist2 = (q - fb.p).squaredNorm();
  if (fa.dist2 < fx.dist2 && fa.dist2 <= fb.dist2) return fa;
  if (fb.dist2 < fx.dist2) return fb;
  return fx;
}

void SineOffsetSegment::bounds(Vec2& lo, Vec2& hi) const {
  // e = c + r·n_L with n_L = (-slope, 1)/w: |e_x - x| <= r and y in [-A, A + r].
  lo = Vec2(x0_ - r_, -a_);
  hi = Vec2(x1_ + r_, a_ + r_);
}

// ---- EllipseSegment ------------------------------------------------------------------------

EllipseSegment::EllipseSegment(const Vec2& centre, double a, double b, double phi)
    : c_(centre), a_(a), b_(b), phi_(phi) {
  if (!(a > 0.0) || !(b > 0.0)) throw std::invalid_argument("EllipseSegment: need a, b > 0");
  const int cells = 128;
  cell_w_ = kTwoPi / cells;
  cell_s_.resize(cells + 1);
  cell_s_[0] = 0.0;
  auto speed = [this](double t) { return std::hypot(a_ * std::sin(t), b_ * std::cos(t)); };
  for (int i = 0; i < cells; ++i) {
    cell_s_[static_cast<std::size_t>(i) + 1] =
        cell_s_[static_cast<std::size_t>(i)] + gauss_legendre8(speed, i * cell_w_, (i + 1) * cell_w_);
  }
  length_ = cell_s_.back();
}

double EllipseSegment::param_end() const { return kTwoPi; }

void EllipseSegment::eval(double t, Vec2& p, Vec2& tan, double& curvature) const {
  t = std::clamp(t, 0.0, kTwoPi);
  const double cs = std::cos(t), sn = std::sin(t);
  const double cp = std::cos(phi_), sp = std::sin(phi_);
  const Vec2 local(a_ * cs, b_ * sn), dlocal(-a_ * sn, b_ * cs);
  p = c_ + Vec2(cp * local.x() - sp * local.y(), sp * local.x() + cp * local.y());
  const Vec2 d(cp * dlocal.x() - sp * dlocal.y(), sp * dlocal.x() + cp * dlocal.y());
  const double speed = d.norm();
  tan = d / speed;
  curvature = a_ * b_ / (speed * speed * speed);
}

double EllipseSegment::arc_of_param(double t) const {
  t = std::clamp(t, 0.0, kTwoPi);
  const std::size_t cells = cell_s_.size() - 1;
  std::size_t i = static_cast<std::size_t>(std::floor(t / cell_w_));
  if (i >= cells) i = cells - 1;
  auto speed = [this](double x) { return std::hypot(a_ * std::sin(x), b_ * std::cos(x)); };
  return cell_s_[i] + gauss_legendre8(speed, static_cast<double>(i) * cell_w_, t);
}

double EllipseSegment::param_of_arc(double u) const {
  u = std::clamp(u, 0.0, length_);
  double t = kTwoPi * u / length_;
  for (int it = 0; it < 60; ++it) {
    const double speed = std::hypot(a_ * std::sin(t), b_ * std::cos(t));
    const double dt = (u - arc_of_param(t)) / speed;
    t = std::clamp(t + dt, 0.0, kTwoPi);
    if (std::abs(dt) < 1e-14) break;
  }
  return t;
}

namespace {

// Eberly's robust bisection for the closest point of an axis-aligned ellipse with semi-axes
// e0 >= e1 > 0 to a point (y0, y1) in the first quadrant; returns the point (x0, x1).
Vec2 ellipse_foot_first_quadrant(double e0, double e1, double y0, double y1) {
  if (y1 > 0.0) {
    if (y0 > 0.0) {
      const double z0 = y0 / e0, z1 = y1 / e1;
      double g = z0 * z0 + z1 * z1 - 1.0;
      if (g == 0.0) return Vec2(y0, y1);
      const double r0 = (e0 / e1) * (e0 / e1);
      const double n0 = r0 * z0;
      double s0 = z1 - 1.0;
      double s1 = g < 0.0 ? 0.0 : std::hypot(n0, z1) - 1.0;
      double s = 0.0;
      for (int i = 0; i < 200; ++i) {
        s = 0.5 * (s0 + s1);
        if (s == s0 || s == s1) break;
        const double ratio0 = n0 / (s + r0), ratio1 = z1 / (s + 1.0);
        g = ratio0 * ratio0 + ratio1 * ratio1 - 1.0;
        if (g > 0.0) {
          s0 = s;
        } else if (g < 0.0) {
          s1 = s;
        } else {
          break;
        }
      }
      return Vec2(r0 * y0 / (s + r0), y1 / (s + 1.0));
    }
    return Vec2(0.0, e1);
  }
  const double numer0 = e0 * y0, denom0 = e0 * e0 - e1 * e1;
  if (numer0 < denom0) {
    const double xde0 = numer0 / denom0;
    return Vec2(e0 * xde0, e1 * std::sqrt(std::max(0.0, 1.0 - xde0 * xde0)));
  }
  return Vec2(e0, 0.0);
}

}  // namespace

Segment::Foot EllipseSegment::foot(const Vec2& q, double /*hint*/) const {
  const double cp = std::cos(phi_), sp = std::sin(phi_);
  const Vec2 d = q - c_;
  const double lx = cp * d.x() + sp * d.y(), ly = -sp * d.x() + cp * d.y();
  const bool swap = b_ > a_;
  const double e0 = swap ? b_ : a_, e1 = swap ? a_ : b_;
  const double y0 = swap ? ly : lx, y1 = swap ? lx : ly;
  const Vec2 fq = ellipse_foot_first_quadrant(e0, e1, std::abs(y0), std::abs(y1));
  const double fx0 = std::copysign(fq.x(), y0), fx1 = std::copysign(fq.y(), y1);
  const double fx = swap ? fx1 : fx0, fy = swap ? fx0 : fx1;  // local (a, b) axes
  Foot f;
  f.param = wrap_0_2pi(std::atan2(fy / b_, fx / a_));
  eval(f.param, f.p, f.t, f.curvature);
  f.dist2 = (fx - lx) * (fx - lx) + (fy - ly) * (fy - ly);
  return f;
}

void EllipseSegment::bounds(Vec2& lo, Vec2& hi) const {
  const double cp = std::cos(phi_), sp = std::sin(phi_);
  const Vec2 half(std::hypot(a_ * cp, b_ * sp), std::hypot(a_ * sp, b_ * cp));
  lo = c_ - half;
  hi = c_ + half;
}

double offset_path_length(const Contour& c, double offset, double step) {
  std::vector<Vec2> pts;
  const int n = c.segment_count();
  ClosestHint hint;
  auto keep = [&](const Vec2& p) {
    if (c.signed_distance(p, &hint) >= offset - 1e-6 * (1.0 + offset)) pts.push_back(p);
  };
  for (int i = 0; i < n; ++i) {
    const double turn = c.corner_turn(i);
    const ContourPoint at = c.at_arc_length(c.segment_start(i));
    if (turn > 0.0) {
      // A convex vertex: the disc rolls round it, its centre on an arc of radius `offset`.
      const Vec2 n_out = Vec2(at.tangent.y(), -at.tangent.x());  // outward normal after the vertex
      const int k = std::max(2, static_cast<int>(std::ceil(turn * offset / step)));
      for (int j = 0; j <= k; ++j) {
        const double a = -turn + turn * j / k;  // from the normal before the vertex to the one after
        keep(at.point + offset * Vec2(n_out.x() * std::cos(a) - n_out.y() * std::sin(a),
                                      n_out.x() * std::sin(a) + n_out.y() * std::cos(a)));
      }
    }
    const double len = c.segment(i).length();
    const int m = std::max(2, static_cast<int>(std::ceil(len / step)));
    for (int j = 0; j < m; ++j) {
      const ContourPoint p = c.at_arc_length(c.segment_start(i) + len * j / m);
      keep(p.point + offset * Vec2(p.tangent.y(), -p.tangent.x()));
    }
  }
  double total = 0.0;
  for (std::size_t i = 0; i < pts.size(); ++i) total += (pts[(i + 1) % pts.size()] - pts[i]).norm();
  return total;
}

}  // namespace visforce::emu
