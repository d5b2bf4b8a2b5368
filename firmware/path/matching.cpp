#include "path/matching.hpp"

#include <cmath>
#include <limits>
#include <span>

namespace visforce::path {

PlanarPose planar_of(const Pose& T_abs_x) {
  const auto& R = T_abs_x.linear();
  return {T_abs_x.translation().x(), T_abs_x.translation().y(), std::atan2(R(1, 0), R(0, 0))};
}

// (6.16)
PlanarPose actual_tool_position(const PlanarPose& measured, double F_abs_x, double F_abs_y, double k_inv) {
  return {measured.x + k_inv * F_abs_x, measured.y + k_inv * F_abs_y, measured.theta};
}

// (6.17)
PlanarPose predict_tool_pose(const PlanarPose& actual, double v_x, double T_vs_s) {
  const double d = v_x * T_vs_s;
  return {actual.x + std::cos(actual.theta) * d, actual.y + std::sin(actual.theta) * d, actual.theta};
}

namespace {

struct SegmentProjection {
  double t = 0.0;      // unclamped parameter along a -> b
  double dist2 = 0.0;  // squared distance to the clamped point
  double side = 0.0;   // cross product sign: + when the query is left of a -> b
};

SegmentProjection project(const PathEntry& a, const PathEntry& b, double x, double y) {
  const double ux = b.x - a.x;
  const double uy = b.y - a.y;
  const double L2 = ux * ux + uy * uy;
  SegmentProjection p;
  p.t = L2 > 0.0 ? ((x - a.x) * ux + (y - a.y) * uy) / L2 : 0.0;
  const double tc = p.t < 0.0 ? 0.0 : (p.t > 1.0 ? 1.0 : p.t);
  const double dx = x - (a.x + tc * ux);
  const double dy = y - (a.y + tc * uy);
  p.dist2 = dx * dx + dy * dy;
  p.side = ux * (y - a.y) - uy * (x - a.x);
  return p;
}

}  // namespace

// (6.17): the predicted pose as a pointer into the log.
Result<PathMatch> match_position(const PathLog& log, double x, double y, double max_overshoot_mm) {
  const int n = log.size();
  if (n < 2) return Status::not_ready;
  if (!std::isfinite(x) || !std::isfinite(y)) return Status::invalid_argument;
  // The nearest entry: the two contiguous runs of the ring in order (the first of equals wins).
  int h = 0;
  double best = std::numeric_limits<double>::infinity();
  int i = 0;
  for (const std::span<const PathEntry> run : {log.first_run(), log.second_run()}) {
    for (const PathEntry& e : run) {
      const double d2 = (e.x - x) * (e.x - x) + (e.y - y) * (e.y - y);
      if (d2 < best) {
        best = d2;
        h = i;
      }
      ++i;
    }
  }
  // The better of the segments before and after h.
  int seg = h == n - 1 ? h - 1 : h;
  SegmentProjection p = project(log.at(seg), log.at(seg + 1), x, y);
  if (h > 0 && h < n - 1) {
    const SegmentProjection q = project(log.at(h - 1), log.at(h), x, y);
    if (q.dist2 < p.dist2) {
      p = q;
      seg = h - 1;
    }
  }
  const PathEntry& a = log.at(seg);
  const PathEntry& b = log.at(seg + 1);
  const double seg_len = b.s - a.s;
  if (seg == 0 && p.t < 0.0 && -p.t * seg_len > max_overshoot_mm) return Status::out_of_range;
  if (seg == n - 2 && p.t > 1.0 && (p.t - 1.0) * seg_len > max_overshoot_mm) return Status::out_of_range;
  const double t = p.t < 0.0 ? 0.0 : (p.t > 1.0 ? 1.0 : p.t);
  PathMatch m;
  m.index = seg + t;
  m.s = a.s + t * seg_len;
  m.x = a.x + t * (b.x - a.x);
  m.y = a.y + t * (b.y - a.y);
  m.theta = a.theta + t * (b.theta - a.theta);
  m.lateral_mm = (p.side >= 0.0 ? 1.0 : -1.0) * std::sqrt(p.dist2);
  m.ahead_mm = log.newest().s - m.s;
  return m;
}

// (3.21), (6.19)
Result<CurvatureAtMatch> curvature_at(const PathLog& log, double match_index, int m,
                                      const vision::CurvatureConfig& config) {
  const int n = log.size();
  if (m < 3 || m > vision::kMaxCurvatureTangents || n < m) return Status::not_ready;
  if (!std::isfinite(match_index)) return Status::invalid_argument;
  // Window whose mean index is nearest the match.
  const int symmetric = static_cast<int>(std::floor(match_index - 0.5 * (m - 1) + 0.5));
  int first = symmetric;
  if (first < 0) first = 0;
  if (first + m > n) first = n - m;
  double s[vision::kMaxCurvatureTangents];
  double th[vision::kMaxCurvatureTangents];
  for (int i = 0; i < m; ++i) {
    const PathEntry& e = log.at(first + i);
    s[i] = e.s;
    th[i] = e.theta;
  }
  const auto fit = vision::estimate_curvature(std::span<const double>(s, static_cast<std::size_t>(m)),
                                              std::span<const double>(th, static_cast<std::size_t>(m)), config);
  if (!fit.ok()) return Status::ill_conditioned;
  CurvatureAtMatch c;
  c.fit = fit.value();
  c.first = first;
  c.m = m;
  c.asymmetry = first - symmetric;
  return c;
}

}  // namespace visforce::path
