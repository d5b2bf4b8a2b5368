#include "vision/corner_detector.hpp"

#include <cmath>

#include "core/units.hpp"
#include "vision/curvature.hpp"

namespace visforce::vision {

const char* to_string(CornerStatus s) {
  switch (s) {
    case CornerStatus::straight: return "straight";
    case CornerStatus::corner: return "corner";
    case CornerStatus::no_corner: return "no_corner";
    case CornerStatus::lost: return "lost";
  }
  return "unknown";
}

Result<Vec2> line_intersection(const PlanarLine& l1, const PlanarLine& l2, double min_sin) {
  const double den = std::sin(l1.theta - l2.theta);
  if (!(std::fabs(den) > min_sin)) return Status::ill_conditioned;
  // (7.3)
  const double d = ((l1.x - l2.x) * std::cos(l2.theta) + (l1.y - l2.y) * std::sin(l2.theta)) / den;
  return Vec2(l1.x - d * std::sin(l1.theta), l1.y + d * std::cos(l1.theta));  // (7.4)
}

Result<Vec2> offset_corner(const PlanarLine& coc_before, const PlanarLine& cc_after) {
  return line_intersection(coc_before, cc_after);  // (7.1)-(7.4)
}

CornerDetection detect_corner(const ImageView& image, const PlanarLine& previous, const CornerConfig& config) {
  CornerDetection det;
  det.normal = scan_contour(image, config.scan);
  if (det.normal.ok()) {
    // Clean, but turned by more than a corner from the previous contour (the lines, θ modulo
    // π): near the vertex the scan can lock onto the edge after the corner. Re-scan then.
    double turn = wrap_angle(det.normal.tangent.theta - previous.theta);
    if (turn > 0.5 * kPi) turn -= kPi;
    if (turn < -0.5 * kPi) turn += kPi;
    if (std::fabs(turn) <= config.min_angle_change) {
      det.status = CornerStatus::straight;
      return det;
    }
  }
  // Suspected corner: the found point furthest along the previous contour direction, or the
  // image centre projected onto the previous line when nothing was found.
  const double tx = -std::sin(previous.theta), ty = std::cos(previous.theta);
  const double nx = std::cos(previous.theta), ny = std::sin(previous.theta);
  double best = -1e300;
  Vec2 c0(previous.x, previous.y);
  bool any = false;
  for (int k = 0; k < det.normal.n_lines; ++k) {
    const ScanPoint& p = det.normal.points[static_cast<std::size_t>(k)];
    if (p.status != EdgeStatus::ok) continue;
    const double along = (p.x_p - previous.x) * tx + (p.y_p - previous.y) * ty;
    if (along > best) {
      best = along;
      c0 = Vec2(p.x_p, p.y_p);
      any = true;
    }
  }
  if (!any) {
    const double along = (0.0 - previous.x) * tx + (0.0 - previous.y) * ty;
    c0 = Vec2(previous.x + along * tx, previous.y + along * ty);
  }
  const double c_x = config.scan.principal.c_x >= 0.0 ? config.scan.principal.c_x : 0.5 * (image.width() - 1);
  const double c_y = config.scan.principal.c_y >= 0.0 ? config.scan.principal.c_y : 0.5 * (image.height() - 1);

  // Re-scan windows: moved from the suspected corner towards the object side (against the
  // normal). When the normal scan found nothing the camera may already be past the vertex by up
  // to one image's travel, so windows further back along the previous contour are tried too.
  double best_score = -1.0;
  const int candidates = any ? 1 : 3;
  for (int back = 0; back < candidates && best_score < 0.0; ++back) {
    const Vec2 corner_guess = c0 - (0.5 * config.rescan_shift * back) * Vec2(tx, ty);
    const Vec2 centre = corner_guess - config.rescan_shift * Vec2(nx, ny);
    for (const double sign : {1.0, -1.0}) {
      ScanConfig sc = config.scan;
      sc.frame.angle = previous.theta + sign * config.rescan_rotation;
      sc.frame.u_c = centre.x() + c_x;
      sc.frame.v_c = c_y - centre.y();
      sc.half_length = static_cast<int>(config.rescan_shift);
      sc.isef.polarity = EdgePolarity::either;
      sc.orient_by_polarity = true;
      sc.lock_polarity = true;
      if (sc.frame.u_c < 0.0 || sc.frame.v_c < 0.0) continue;
      const ContourScan s = scan_contour(image, sc);
      if (!s.ok()) continue;
      // Prefer the re-scan whose lines cross the contour most squarely.
      const double score = s.n_found + std::cos(s.tangent.theta - sc.frame.angle) * std::cos(s.tangent.theta - sc.frame.angle);
      if (score > best_score) {
        best_score = score;
        det.rescan = s;
        det.rescan_angle = sc.frame.angle;
      }
    }
  }
  if (best_score < 0.0) {
    det.status = CornerStatus::lost;
    return det;
  }
  det.delta_theta = wrap_angle(det.rescan.tangent.theta - previous.theta);
  if (std::fabs(det.delta_theta) < config.min_angle_change) {
    det.status = CornerStatus::no_corner;
    return det;
  }
  const PlanarLine after{det.rescan.tangent.point_x, det.rescan.tangent.point_y, det.rescan.tangent.theta};
  const auto c = line_intersection(previous, after);
  if (!c) {
    det.status = CornerStatus::no_corner;
    return det;
  }
  det.corner = *c;
  det.status = CornerStatus::corner;
  return det;
}

}  // namespace visforce::vision
