#pragma once
// Contour scanner of §6.4.3: n scan lines symmetric about the image centre, a start point found
// on the centre line over the whole width, then a narrowed search window that follows the
// contour from line to line. Each line is searched with the ISEF operator (3.18). The scan
// lines may be rows (the normal case) or lines of a frame shifted and rotated in the image (the
// re-scan of the corner detector, §7.2), sampled bilinearly.

#include <array>
#include <cstdint>

#include "core/least_squares.hpp"
#include "vision/image.hpp"
#include "vision/isef.hpp"

namespace visforce::vision {

/// Most scan lines one scan takes (the book uses 7 to 11).
inline constexpr int kMaxScanLines = 31;

/// Placement of the scan lines in the image. Lines are parallel to the frame's a axis and lie
/// at b = k·line_spacing, k = -(n-1)/2 .. (n-1)/2 (for even n, half a spacing off centre). With
/// angle = 0 the a axis is the image's x_p (right) and b its y_p (up).
struct ScanFrame {
  double u_c = -1.0;  ///< frame origin in pixels; negative: the row/column at the image centre
  double v_c = -1.0;
  double angle = 0.0;  ///< rotation of the frame w.r.t. the image (rad, counter-clockwise)
};

struct ScanConfig {
  int n_lines = 9;            ///< n of §6.4.3
  int line_spacing = 2;       ///< pixels between lines; even keeps them on one field (§3.7)
  int search_half_width = 6;  ///< half width of the tracking window (pixels)
  int half_length = -1;       ///< half length of a rotated scan line; negative: to the border
  double max_residual = 0.5;  ///< a point further than this from the fitted line is a jump (§7.2)
  /// > 0: points that miss the line by more than max_residual but lie within it of a curve
  /// x = c0 + c1·y + c2·y² whose radius at the centre line is at least this (pixels) are the
  /// contour, not a jump: a tight arc seen over the scan's span (its sagitta L²/8R exceeds
  /// max_residual). The tangent is then the curve's at the centre line. A corner's kink fits
  /// such a curve only with a far smaller radius. 0: off (the book's straight-line model).
  double min_curve_radius = 0.0;
  int min_points = 5;         ///< fewer found points: the scan fails
  bool use_tls = true;        ///< TLS (6.9) or OLS line fit
  /// step_area: the side levels of the edge averaged over the scan's lines (one object, one
  /// background) instead of each line's own 8 + 8 pixels.
  bool pool_levels = true;
  /// Resolve θ over the full circle from the edge polarity, so that (cos θ, sin θ) points from
  /// the dark object to the bright environment (used by rotated re-scans, where the contour
  /// may run in any direction). Off: θ in (-π/2, π/2) as in (6.9).
  bool orient_by_polarity = false;
  /// After the first edge is found, accept only edges of the same polarity on the other lines
  /// (for `either` searches near other edges, e.g. the re-scan beside a corner).
  bool lock_polarity = false;
  IsefConfig isef{};
  ScanFrame frame{};
  PrincipalPoint principal{-1.0, -1.0};  ///< negative: the image centre
};

enum class ScanStatus : std::uint8_t {
  ok = 0,
  no_start_point,  ///< the centre line has no edge
  too_few_points,  ///< fewer than min_points lines found the contour (empty scan lines)
  jump,            ///< a point lies off the line through the others (§7.2)
  fit_failed,      ///< the line fit is degenerate or ill-conditioned
  invalid_config,  ///< n_lines, spacing or the frame do not fit the image
};

const char* to_string(ScanStatus s);

/// One scan line's outcome.
struct ScanPoint {
  EdgeStatus status = EdgeStatus::no_edge;
  double a = 0.0;    ///< edge position along the line, scan-frame units (pixels)
  double b = 0.0;    ///< the line's offset in the scan frame
  double u = 0.0;    ///< the edge in pixel coordinates
  double v = 0.0;
  double x_p = 0.0;  ///< the edge in image-plane coordinates (right, up), pixels
  double y_p = 0.0;
  double strength = 0.0;
  bool rising = true;  ///< grey level increases along the line through the edge
};

/// The tangent model of one scan (§3.8.1, (6.9)).
struct TangentLine {
  double x_p = 0.0;      ///< ^c x_p: x_p of the contour line at y_p = 0 (pixels)
  double theta = 0.0;    ///< ^c θ: contour angle from the y_p axis, counter-clockwise (rad)
  double point_x = 0.0;  ///< a point of the line near the scan centre (x_p, y_p), pixels
  double point_y = 0.0;
  LineFit fit{};         ///< x = a·y + b in the scan frame (a along lines, b across)
};

struct ContourScan {
  ScanStatus status = ScanStatus::invalid_config;
  std::array<ScanPoint, kMaxScanLines> points{};
  int n_lines = 0;
  int n_found = 0;
  double origin_x_p = 0.0;   ///< the scan frame's origin in image-plane coordinates (pixels)
  double origin_y_p = 0.0;
  double frame_angle = 0.0;  ///< the scan frame's rotation (rad)
  TangentLine tangent{};
  bool curved = false;  ///< the tangent is the second-order fit's (ScanConfig::min_curve_radius)
  bool ok() const { return status == ScanStatus::ok; }
};

/// Scans `image` and fits the tangent. (6.8), (6.9)
ContourScan scan_contour(const ImageView& image, const ScanConfig& config = {});

/// Fits the tangent model through the found points of a scan (updates scan.status).
void fit_tangent(ContourScan& scan, const ScanConfig& config);

}  // namespace visforce::vision
