#include "path/speed_preview.hpp"

#include <cmath>

#include "vision/curvature.hpp"

namespace visforce::path {

namespace {

/// Index of the last entry with s <= `s` (0 when s is before the log).
int entry_before(const PathLog& log, double s) {
  int lo = 0, hi = log.size() - 1;
  while (lo < hi) {
    const int mid = (lo + hi + 1) / 2;
    if (log.at(mid).s <= s) {
      lo = mid;
    } else {
      hi = mid - 1;
    }
  }
  return lo;
}

/// The contour point of entry i: the tool-path point moved back by r_t along its normal.
Vec2 contour_point(const PathEntry& e, const SpeedPreviewConfig& cfg) {
  const double r = cfg.offset_sign * cfg.r_t;
  return {e.x - r * std::cos(e.theta), e.y - r * std::sin(e.theta)};
}

/// B on the segment P→Q with |B − A| = L, given |P − A| < L <= |Q − A| (the far root).
Vec2 point_at_distance(const Vec2& A, const Vec2& P, const Vec2& Q, double L) {
  const Vec2 d = Q - P;
  const Vec2 f = P - A;
  const double a = d.squaredNorm();
  if (!(a > 0.0)) return Q;
  const double b = f.dot(d);
  const double c = f.squaredNorm() - L * L;
  const double disc = b * b - a * c;
  const double t = (-b + std::sqrt(disc > 0.0 ? disc : 0.0)) / a;
  return P + (t < 0.0 ? 0.0 : (t > 1.0 ? 1.0 : t)) * d;
}

}  // namespace

Vec3 log_point_at(const PathLog& log, double s) {
  if (log.empty()) return Vec3::Zero();
  const int i = entry_before(log, s);
  const PathEntry& a = log.at(i);
  if (i + 1 >= log.size() || s <= a.s) return {a.x, a.y, a.theta};
  const PathEntry& b = log.at(i + 1);
  const double ds = b.s - a.s;
  const double t = ds > 0.0 ? (s - a.s) / ds : 0.0;
  const double u = t > 1.0 ? 1.0 : t;
  return {a.x + u * (b.x - a.x), a.y + u * (b.y - a.y), a.theta + u * (b.theta - a.theta)};
}

SpeedPreview speed_preview(const PathLog& log, double s_tool, const SpeedPreviewConfig& cfg, const Vec2* ahead) {
  SpeedPreview out;
  out.station_mm = cfg.station_mm;
  if (log.size() < 2 || !(cfg.station_mm > 0.0) || !std::isfinite(s_tool)) return out;
  const double s_first = log.at(0).s;
  const double s_last = log.newest().s;
  const double half = 0.5 * (cfg.kappa_window_mm > 0.0 ? cfg.kappa_window_mm : cfg.station_mm);
  // κ_i: the turn of θ across the window, clipped to the log.
  for (int i = 0; i < kPreviewStations; ++i) {
    const double s = s_tool + i * cfg.station_mm;
    if (s > s_last) break;
    const double s0 = s - half < s_first ? s_first : s - half;
    const double s1 = s + half > s_last ? s_last : s + half;
    if (!(s1 - s0 > 1e-6)) break;
    out.kappa[i] = static_cast<float>((log_point_at(log, s1).z() - log_point_at(log, s0).z()) / (s1 - s0));
    out.n_kappa = i + 1;
  }
  // φ_i: heading of the chord from A_i to the contour point at r_AB. The contour is the log's
  // points from around the tool on, then the look-ahead point; B advances with A, so one pass.
  double phi[kPreviewStations + 1] = {};
  int n_phi = 0;
  const double L = cfg.r_AB_mm;
  int k = entry_before(log, s_tool);
  const int n_contour = log.size() + (ahead != nullptr ? 1 : 0);
  auto contour = [&](int j) { return j < log.size() ? contour_point(log.at(j), cfg) : *ahead; };
  for (int i = 0; i <= kPreviewStations && L > 0.0; ++i) {
    const double s = s_tool + i * cfg.station_mm;
    if (s > s_last) break;
    const Vec3 a3 = log_point_at(log, s);
    const Vec2 A(a3.x(), a3.y());
    while (k < n_contour && (contour(k) - A).norm() < L) ++k;
    if (k >= n_contour || k == 0) break;
    const Vec2 B = point_at_distance(A, contour(k - 1), contour(k), L);
    const double heading = std::atan2(B.y() - A.y(), B.x() - A.x());
    phi[n_phi] = n_phi == 0 ? heading : phi[n_phi - 1] + vision::wrap_angle(heading - phi[n_phi - 1]);
    ++n_phi;
    if (k > 0) --k;  // the next A may need the same segment
  }
  // φ'_i: central differences, one-sided at the ends.
  const double ds = cfg.station_mm;
  const int n_turn = n_phi >= 2 ? (n_phi - 1 < kPreviewStations ? n_phi - 1 : kPreviewStations) : 0;
  for (int i = 0; i < n_turn; ++i) {
    const double d = i == 0 ? (phi[1] - phi[0]) / ds : (phi[i + 1] - phi[i - 1]) / (2.0 * ds);
    out.ee_turn[i] = static_cast<float>(d);
  }
  out.n_turn = n_turn;
  return out;
}

}  // namespace visforce::path
