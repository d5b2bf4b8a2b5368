#include "sensors/outline_tessellation.hpp"

#include <algorithm>
#include <cmath>

namespace visforce::emu {

namespace {

double cross2(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }

// Distance from x to the segment [a, b].
double segment_distance(const Vec2& x, const Vec2& a, const Vec2& b) {
  const Vec2 ab = b - a;
  const double l2 = ab.squaredNorm();
  const double s = l2 > 0.0 ? std::clamp((x - a).dot(ab) / l2, 0.0, 1.0) : 0.0;
  return (x - a - s * ab).norm();
}

struct Cubic {
  Vec2 c0, c1, c2, c3;
  Vec2 at(double t) const { return ((c3 * t + c2) * t + c1) * t + c0; }
  Vec2 d1(double t) const { return (3.0 * t * c3 + 2.0 * c2) * t + c1; }
  Vec2 d2(double t) const { return 6.0 * t * c3 + 2.0 * c2; }
};

// Hermite cubic from p0 to p1 with unit tangents t0, t1; tangent length m = chord/cos²(θ/4)
// makes it the usual cubic approximation of a circular arc turning by θ.
Cubic hermite(const Vec2& p0, const Vec2& t0, const Vec2& p1, const Vec2& t1) {
  const double chord = (p1 - p0).norm();
  const double theta = std::abs(std::atan2(cross2(t0, t1), t0.dot(t1)));
  const double c = std::cos(0.25 * theta);
  const double m = chord / (c * c);
  Cubic h;
  h.c0 = p0;
  h.c1 = m * t0;
  h.c2 = 3.0 * (p1 - p0) - 2.0 * m * t0 - m * t1;
  h.c3 = 2.0 * (p0 - p1) + m * t0 + m * t1;
  return h;
}

// Parameter of the point of h nearest to x, from the start t (Newton, clamped).
double nearest_param(const Cubic& h, const Vec2& x, double t) {
  for (int it = 0; it < 8; ++it) {
    const Vec2 r = h.at(t) - x, b1 = h.d1(t), b2 = h.d2(t);
    const double g2 = b1.squaredNorm() + r.dot(b2);
    if (!(g2 > 0.0)) break;
    const double tn = std::clamp(t - r.dot(b1) / g2, 0.0, 1.0);
    const bool done = std::abs(tn - t) < 1e-13;
    t = tn;
    if (done) break;
  }
  return t;
}

}  // namespace

OutlineTessellation::OutlineTessellation(const Contour& contour, double tolerance,
                                         double max_chord, double max_turn)
    : tol_(tolerance), max_chord_(max_chord), max_turn_(max_turn) {
  const int n = contour.segment_count();
  // Sharp corners (Contour's rule: a non-zero turn at the start of a segment).
  std::vector<int> vertex_of(static_cast<std::size_t>(n), -1);
  for (int i = 0; i < n; ++i) {
    if (contour.corner_turn(i) == 0.0) continue;
    Vec2 pa, pseudo;
    contour.corner_vertex(i, pa, pseudo);
    vertex_of[static_cast<std::size_t>(i)] = static_cast<int>(vertex_point_.size());
    vertex_point_.push_back(pa);
    vertex_pseudo_.push_back(pseudo);
  }
  for (int i = 0; i < n; ++i) {
    const Segment& seg = contour.segment(i);
    const std::size_t first = pieces_.size();
    const double t0 = seg.param_begin(), t1 = seg.param_end();
    const int parts = std::max(1, static_cast<int>(std::ceil(seg.length() / max_chord_)));
    Vec2 pa, ta;
    double k;
    seg.eval(t0, pa, ta, k);
    for (int j = 1; j <= parts; ++j) {
      const double tb = j == parts ? t1 : t0 + (t1 - t0) * j / parts;
      const double tprev = t0 + (t1 - t0) * (j - 1) / parts;
      Vec2 pb, tangent_b;
      seg.eval(tb, pb, tangent_b, k);
      add_pieces(seg, tprev, tb, pa, ta, pb, tangent_b, 0);
      pa = pb;
      ta = tangent_b;
    }
    pieces_[first].start_vertex = vertex_of[static_cast<std::size_t>(i)];
    pieces_.back().end_vertex = vertex_of[static_cast<std::size_t>((i + 1) % n)];
  }
  const std::size_t chunks = (pieces_.size() + kChunk - 1) / kChunk;
  chunk_lo_.resize(chunks);
  chunk_hi_.resize(chunks);
  for (std::size_t c = 0; c < chunks; ++c) {
    Vec2 lo = Vec2::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
    for (std::size_t i = c * kChunk; i < std::min(pieces_.size(), (c + 1) * kChunk); ++i) {
      lo = lo.cwiseMin(pieces_[i].lo);
      hi = hi.cwiseMax(pieces_[i].hi);
    }
    chunk_lo_[c] = lo;
    chunk_hi_[c] = hi;
  }
}

void OutlineTessellation::add_pieces(const Segment& seg, double ta, double tb, const Vec2& pa,
                                     const Vec2& na, const Vec2& pb, const Vec2& nb, int depth) {
  const Cubic h = hermite(pa, na, pb, nb);
  const double chord = (pb - pa).norm();
  const double turn = std::abs(std::atan2(cross2(na, nb), na.dot(nb)));
  bool ok = chord <= max_chord_ && turn <= max_turn_;
  // Distance of the true outline from the cubic, and the tangent error, at interior points.
  for (int q = 1; ok && q <= 3; ++q) {
    const double u = q / 4.0;
    Vec2 p, t;
    double k;
    seg.eval(ta + u * (tb - ta), p, t, k);
    const double s = nearest_param(h, p, u);
    const Vec2 d1 = h.d1(s);
    const double ang = std::abs(cross2(d1 / d1.norm(), t));
    ok = (h.at(s) - p).norm() <= tol_ && ang <= 10.0 * tol_;
  }
  if (!ok && depth < 40 && chord > 1e-9) {
    const double tm = 0.5 * (ta + tb);
    Vec2 pm, nm;
    double k;
    seg.eval(tm, pm, nm, k);
    add_pieces(seg, ta, tm, pa, na, pm, nm, depth + 1);
    add_pieces(seg, tm, tb, pm, nm, pb, nb, depth + 1);
    return;
  }
  Piece p;
  p.c0 = h.c0;
  p.c1 = h.c1;
  p.c2 = h.c2;
  p.c3 = h.c3;
  p.a = pa;
  p.len = chord;
  p.e = chord > 0.0 ? Vec2((pb - pa) / chord) : Vec2::UnitX();
  // The cubic lies in the hull of its Bezier control points; the true outline within tol_ of it.
  const Vec2 q1 = pa + h.c1 / 3.0, q2 = pb - (h.c1 + 2.0 * h.c2 + 3.0 * h.c3) / 3.0;
  p.sag = std::max(segment_distance(q1, pa, pb), segment_distance(q2, pa, pb)) + tol_;
  p.lo = pa.cwiseMin(pb).cwiseMin(q1).cwiseMin(q2) - Vec2::Constant(tol_);
  p.hi = pa.cwiseMax(pb).cwiseMax(q1).cwiseMax(q2) + Vec2::Constant(tol_);
  max_sag_ = std::max(max_sag_, p.sag);
  pieces_.push_back(p);
}

bool OutlineTessellation::pieces_in_box(const Vec2& lo, const Vec2& hi, std::vector<int>& out) const {
  for (std::size_t c = 0; c < chunk_lo_.size(); ++c) {
    if (chunk_lo_[c].x() > hi.x() || chunk_hi_[c].x() < lo.x() || chunk_lo_[c].y() > hi.y() ||
        chunk_hi_[c].y() < lo.y()) {
      continue;
    }
    for (std::size_t i = c * kChunk; i < std::min(pieces_.size(), (c + 1) * kChunk); ++i) {
      const Piece& p = pieces_[i];
      if (p.lo.x() > hi.x() || p.hi.x() < lo.x() || p.lo.y() > hi.y() || p.hi.y() < lo.y()) continue;
      if (out.size() == out.capacity()) return false;
      out.push_back(static_cast<int>(i));
    }
  }
  return true;
}

double OutlineTessellation::chord_distance(int i, const Vec2& q) const {
  const Piece& p = pieces_[static_cast<std::size_t>(i)];
  const double rx = q.x() - p.a.x(), ry = q.y() - p.a.y();
  const double s = std::clamp(rx * p.e.x() + ry * p.e.y(), 0.0, p.len);
  const double dx = rx - s * p.e.x(), dy = ry - s * p.e.y();
  return std::sqrt(dx * dx + dy * dy);
}

OutlineTessellation::Foot OutlineTessellation::foot(int i, const Vec2& q) const {
  const Piece& p = pieces_[static_cast<std::size_t>(i)];
  // Newton on g(t) = ½|B(t) − q|² from the chord projection: the piece turns by at most
  // max_turn, so this starts close to the foot (scalar code: this is the renderer's inner loop).
  const double qx = q.x() - p.c0.x(), qy = q.y() - p.c0.y();
  const double ax = p.c1.x(), ay = p.c1.y(), bx = p.c2.x(), by = p.c2.y(), cx = p.c3.x(), cy = p.c3.y();
  double t = p.len > 0.0 ? std::clamp((qx * p.e.x() + qy * p.e.y()) / p.len, 0.0, 1.0) : 0.0;
  // Quadratic convergence: a step below 1e-7 leaves an error of order 1e-14 of the piece.
  for (int it = 0; it < 6; ++it) {
    const double rx = ((cx * t + bx) * t + ax) * t - qx, ry = ((cy * t + by) * t + ay) * t - qy;
    const double d1x = (3.0 * cx * t + 2.0 * bx) * t + ax, d1y = (3.0 * cy * t + 2.0 * by) * t + ay;
    const double d2x = 6.0 * cx * t + 2.0 * bx, d2y = 6.0 * cy * t + 2.0 * by;
    const double g2 = d1x * d1x + d1y * d1y + rx * d2x + ry * d2y;
    if (!(g2 > 0.0)) break;
    const double tn = std::clamp(t - (rx * d1x + ry * d1y) / g2, 0.0, 1.0);
    const bool done = std::abs(tn - t) < 1e-7;
    t = tn;
    if (done) break;
  }
  Foot f;
  f.piece = i;
  f.t = t;
  const double rx = ((cx * t + bx) * t + ax) * t - qx, ry = ((cy * t + by) * t + ay) * t - qy;
  f.dist2 = rx * rx + ry * ry;
  // The ends as fallbacks (a query beyond the centre of curvature of a tight piece).
  const double d0 = qx * qx + qy * qy;
  const double ex = qx - p.len * p.e.x(), ey = qy - p.len * p.e.y();
  const double d1 = ex * ex + ey * ey;
  if (d0 < f.dist2 && d0 <= d1) {
    f.t = 0.0;
    f.dist2 = d0;
  } else if (d1 < f.dist2) {
    f.t = 1.0;
    f.dist2 = d1;
  }
  return f;
}

double OutlineTessellation::signed_distance(const Vec2& q, const Foot& f, Vec2& gradient) const {
  const Piece& p = pieces_[static_cast<std::size_t>(f.piece)];
  const double dist = std::sqrt(f.dist2);
  int v = -1;
  if (f.t <= 0.0 && p.start_vertex >= 0) {
    v = p.start_vertex;
  } else if (f.t >= 1.0 && p.end_vertex >= 0) {
    v = p.end_vertex;
  }
  if (v < 0) {
    const double t = f.t;
    const double d1x = (3.0 * p.c3.x() * t + 2.0 * p.c2.x()) * t + p.c1.x();
    const double d1y = (3.0 * p.c3.y() * t + 2.0 * p.c2.y()) * t + p.c1.y();
    const double inv = 1.0 / std::sqrt(d1x * d1x + d1y * d1y);
    const double nx = d1y * inv, ny = -d1x * inv;  // right of the tangent: outward
    gradient = Vec2(nx, ny);
    const double rx = q.x() - (((p.c3.x() * t + p.c2.x()) * t + p.c1.x()) * t + p.c0.x());
    const double ry = q.y() - (((p.c3.y() * t + p.c2.y()) * t + p.c1.y()) * t + p.c0.y());
    return rx * nx + ry * ny >= 0.0 ? dist : -dist;
  }
  // A sharp corner: the sign from the pseudo-normal, the gradient along q − vertex.
  const Vec2 diff = q - (f.t <= 0.0 ? p.a : Vec2(p.a + p.len * p.e));
  const Vec2& pseudo = vertex_pseudo_[static_cast<std::size_t>(v)];
  const double sign = diff.dot(pseudo) >= 0.0 ? 1.0 : -1.0;
  gradient = dist > 0.0 ? Vec2(sign * diff / dist) : Vec2(pseudo.normalized());
  return sign * dist;
}

}  // namespace visforce::emu
