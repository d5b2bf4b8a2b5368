#pragma once
// Image features of the 3D alignment task of chapter 5 (§5.2): the signed areas XS_ra, YS_ra
// (centring) and XYS_ra (rotation about z) of Appendix A.5, the edge angles α1, α2, β1, β2 of a
// rectangle measured by relative area in small windows on its four edges (5.1)/(5.2), its
// perceived width w_p and the depth (5.4); the width and height of a circle or ellipse (§5.1);
// and the centroid of a dark blob (the calibration point of §3.9.6).

#include <cstdint>

#include "core/status.hpp"
#include "vision/camera_model.hpp"
#include "vision/image.hpp"
#include "vision/isef.hpp"
#include "vision/relative_area.hpp"

namespace visforce::vision {

enum class AlignmentError : std::uint8_t {
  none = 0,
  empty_image,
  no_object,          ///< no pixel below the threshold
  edge_out_of_view,   ///< an edge window does not fit inside the image
  edge_not_measured,  ///< relative area failed in an edge window
  invalid_argument,   ///< window size not even and >= 4
};

const char* to_string(AlignmentError e);

/// Centroid of the object pixels (I < threshold), pixel coordinates: the average of their
/// (u, v), so sub-pixel (§3.9.6).
struct Centroid {
  double u = 0.0;
  double v = 0.0;
  std::int32_t pixels = 0;
};

Result<Centroid, AlignmentError> centroid(const ImageView& image, std::uint8_t threshold = kDefaultThreshold);

/// Bounding extent of the object pixels: width and height of a circle or ellipse as §5.1 uses
/// them (whole pixels, no averaging).
struct ObjectExtent {
  int u_min = 0, u_max = 0, v_min = 0, v_max = 0;
  int width = 0;   ///< u_max - u_min + 1
  int height = 0;  ///< v_max - v_min + 1
  int delta_h = 0; ///< Δh_p = width - height (§5.3.3)
};

Result<ObjectExtent, AlignmentError> object_extent(const ImageView& image, std::uint8_t threshold = kDefaultThreshold);

/// How the edge angles and offsets in the four windows are measured.
enum class EdgeMethod : std::uint8_t {
  /// The book's: relative area of the thresholded window (3.15)/(3.16). Its angle is quantised
  /// (min_measurable_angle), which limits the tilt resolution of (5.1)/(5.2).
  relative_area,
  /// Beyond the book: an ISEF edge (3.18) on every other line across the edge, sub-pixel, and an
  /// OLS line through them (3.19); resolves edge angles about ten times finer.
  isef_lines,
};

const char* to_string(EdgeMethod m);

/// Longest edge window the ISEF method accepts (pixels).
inline constexpr int kMaxEdgeWindow = 128;

struct RectangleConfig {
  std::uint8_t threshold = kDefaultThreshold;
  int window = 32;  ///< side of the square edge windows (even; ≤ kMaxEdgeWindow for isef_lines)
  PrincipalPoint principal{-1.0, -1.0};  ///< negative: the image centre
  EdgeMethod edge_method = EdgeMethod::relative_area;
  /// for isef_lines (the polarity is set per edge); the |D1| moment, whose smoothing suits the
  /// 24 short, blurred lines of an edge window better than the step area (docs/vision.md)
  IsefConfig isef{.subpixel = SubpixelMethod::d1_moment};
};

/// Features of a dark rectangle lying roughly centred and horizontal in the image.
struct RectangleFeatures {
  SignedAreas areas{};        ///< XS_ra, YS_ra, XYS_ra of the whole image (A.29)–(A.31)
  double alpha1 = 0.0;        ///< angle of the left edge from the y_p axis (rad)
  double alpha2 = 0.0;        ///< angle of the right edge
  double beta1 = 0.0;         ///< angle of the bottom edge from the x_p axis (rad)
  double beta2 = 0.0;         ///< angle of the top edge
  double delta_alpha = 0.0;   ///< α1 - α2, drives ω_x (5.1)
  double delta_beta = 0.0;    ///< β1 - β2, drives ω_y (5.2)
  double x_left = 0.0;        ///< x_p of the left and right edges on the centre row (pixels)
  double x_right = 0.0;
  double y_bottom = 0.0;      ///< y_p of the bottom and top edges on the centre column
  double y_top = 0.0;
  double w_p = 0.0;           ///< perceived width x_right - x_left (pixels)
  double h_p = 0.0;           ///< perceived height y_top - y_bottom
};

/// The rectangle features by relative area in four edge windows. (5.1), (5.2), (A.29)–(A.31)
Result<RectangleFeatures, AlignmentError> rectangle_features(const ImageView& image, const RectangleConfig& config = {});

}  // namespace visforce::vision
