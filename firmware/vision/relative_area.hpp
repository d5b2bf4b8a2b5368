#pragma once
// Relative-area (pixel-weighting) features of a thresholded image (§3.6, Appendix A.4–A.5):
// the contour offset and angle (3.15)/(3.16), the point-symmetry test (A.24)–(A.28) that tells a
// straight contour from a curved one, and the signed areas XS_ra, YS_ra, XYS_ra (A.29)–(A.31)
// of the alignment task of chapter 5. One or two passes over the pixels, no allocation.

#include <cstdint>

#include "core/status.hpp"
#include "vision/image.hpp"

namespace visforce::vision {

/// Default grey-level threshold between the dark object and the bright environment (§3.6).
inline constexpr std::uint8_t kDefaultThreshold = 120;

/// Where the dark object lies relative to the contour. The book derives (3.15)/(3.16) for
/// `left` (a vertical contour entering at the bottom and leaving at the top); the other three
/// are the same equations applied in a frame rotated by a multiple of 90° (§3.6, fourth remark).
enum class ObjectSide : std::uint8_t {
  left,   ///< vertical contour, object on the left (the book's case)
  right,  ///< vertical contour, object on the right
  below,  ///< horizontal contour, object below it
  above,  ///< horizontal contour, object above it
};

const char* to_string(ObjectSide side);

enum class RelativeAreaError : std::uint8_t {
  none = 0,
  empty_image,  ///< a view without pixels
  odd_size,     ///< the halves of (3.16)/(A.29)–(A.31) need an even width and height
  no_contour,   ///< every pixel is object, or every pixel is environment
};

const char* to_string(RelativeAreaError e);

struct RelativeAreaConfig {
  std::uint8_t threshold = kDefaultThreshold;  ///< Obj(u,v) = I(u,v) < threshold (3.13)
  ObjectSide side = ObjectSide::left;
  /// threshold_1 of (A.28) as a multiple of the image length along the contour (2·y_s).
  double symmetry_factor = 2.0;
};

/// Contour features of one image by relative area.
///
/// For a vertical contour (`left`, `right`) `offset` is ^c x_p: the contour's distance from the
/// image centre along x_p (pixels, positive to the right), and `theta` is ^c θ: the angle of the
/// contour from the image's y_p axis, counter-clockwise positive, so the contour is
/// x_p = tan(-θ)·y_p + offset. For a horizontal contour (`below`, `above`) `offset` is the
/// contour's y_p at the centre (positive up) and `theta` its angle from the x_p axis,
/// counter-clockwise positive: y_p = tan(θ)·x_p + offset.
struct RelativeAreaContour {
  double offset = 0.0;  ///< (3.15) / (A.21), pixels
  double theta = 0.0;   ///< (3.16) / (A.23), rad
  /// The sums in the frame where the object lies left (the book's frame): T_ra (A.20),
  /// YS_ra (A.22) and SXS_ra (A.24), and that frame's size across (x_s) and along (y_s).
  std::int32_t t_ra = 0;
  std::int32_t ys_ra = 0;
  std::int32_t sxs_ra = 0;
  int x_s = 0;
  int y_s = 0;
  /// SXS_ra - |YS_ra| + (x_s + 2·x_p)·y_s/2 of (A.27)/(A.28), pixels; near 0 for a straight
  /// contour.
  double symmetry_residual = 0.0;
  double symmetry_threshold = 0.0;  ///< threshold_1 = symmetry_factor · y_s (A.28)
  bool point_symmetric = false;     ///< |residual| < threshold_1 (A.28)
  /// The four-corner check of §3.6: object at both corners of the object side, environment at
  /// both others, i.e. the contour crosses the two image sides (3.15)/(3.16) assume.
  bool crosses_expected_sides = false;
};

/// Contour offset, angle and point symmetry of `image` by relative area.
/// (3.13)–(3.17), (A.18)–(A.28)
Result<RelativeAreaContour, RelativeAreaError> relative_area_contour(const ImageView& image,
                                                                     const RelativeAreaConfig& config = {});

/// The signed relative areas of a dark object in the image (Appendix A.5), in pixels.
struct SignedAreas {
  std::int32_t xs_ra = 0;   ///< object pixels right of centre minus left of it (A.29)
  std::int32_t ys_ra = 0;   ///< object pixels above centre minus below it (A.30)
  std::int32_t xys_ra = 0;  ///< quadrants 1+3 minus quadrants 2+4 (A.31)
  std::int32_t object_pixels = 0;
};

/// XS_ra, YS_ra, XYS_ra of `image`. (A.29)–(A.31)
Result<SignedAreas, RelativeAreaError> signed_areas(const ImageView& image,
                                                    std::uint8_t threshold = kDefaultThreshold);

/// Smallest non-zero |^c θ| that (3.16) can report for an image y_s pixels high: one pixel of
/// YS_ra. (3.16)
double min_measurable_angle(int y_s);

}  // namespace visforce::vision
