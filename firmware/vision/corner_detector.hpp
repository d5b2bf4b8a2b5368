#pragma once
// Corner detection of §7.2. A normal scan whose points jump, or whose lines come back empty,
// means the contour changes direction inside the scan window. The image is then scanned again
// with the window shifted towards the object side (away from the suspected corner) and rotated
// by ±45°; if that scan is clean, its orientation is compared with the contour's previous one
// and a corner is reported when they differ by more than a threshold. The corner itself is the
// intersection of the two contour lines (7.2)–(7.4).

#include <cstdint>

#include "core/status.hpp"
#include "vision/contour_scanner.hpp"

namespace visforce::vision {

/// A line in the plane through (x, y) whose tangent has angle θ from the y axis (counter-
/// clockwise), i.e. direction (-sin θ, cos θ) and normal (cos θ, sin θ): the convention of the
/// contour frame (6.11) and of (7.2).
struct PlanarLine {
  double x = 0.0;
  double y = 0.0;
  double theta = 0.0;
};

/// Intersection of two lines by (7.3)/(7.4); `ill_conditioned` when they are (nearly) parallel.
Result<Vec2> line_intersection(const PlanarLine& first, const PlanarLine& second, double min_sin = 1e-6);

/// The offset corner of (7.1): where the tool's path (the corrected offset contour before the
/// corner) meets the corrected contour after it. (7.1)–(7.4)
Result<Vec2> offset_corner(const PlanarLine& coc_before, const PlanarLine& cc_after);

struct CornerConfig {
  ScanConfig scan{};                      ///< the normal scan (§6.4.3)
  double rescan_rotation = 0.785398163397448;  ///< 45° (§7.2, footnote 2)
  double rescan_shift = 18.0;             ///< pixels from the suspected corner to the new window
  double min_angle_change = 0.35;         ///< rad (20°): a smaller change is not a corner
};

enum class CornerStatus : std::uint8_t {
  straight = 0,  ///< the normal scan is clean: no corner in view
  corner,        ///< the re-scan is clean and turned by more than min_angle_change
  no_corner,     ///< the re-scan is clean but the orientation hardly changed
  lost,          ///< neither the normal scan nor a re-scan found a clean contour
};

const char* to_string(CornerStatus s);

struct CornerDetection {
  CornerStatus status = CornerStatus::lost;
  ContourScan normal{};      ///< the first scan
  ContourScan rescan{};      ///< the accepted re-scan (valid for corner / no_corner)
  double rescan_angle = 0.0; ///< frame angle of the accepted re-scan (rad)
  double delta_theta = 0.0;  ///< θ(re-scan) - θ(previous), wrapped to (-π, π]
  Vec2 corner = Vec2::Zero();  ///< image-plane position (pixels) of the corner, for `corner`
};

/// Runs the normal scan and, when it fails, the re-scan. `previous` is the contour line last
/// measured before the corner, expressed in this image's plane coordinates (pixels, θ as in
/// PlanarLine); it orients the re-scan and is the first line of the corner intersection.
CornerDetection detect_corner(const ImageView& image, const PlanarLine& previous, const CornerConfig& config = {});

}  // namespace visforce::vision
