#include "vision/relative_area.hpp"

#include <cmath>
#include <cstddef>

namespace visforce::vision {

const char* to_string(ObjectSide side) {
  switch (side) {
    case ObjectSide::left: return "left";
    case ObjectSide::right: return "right";
    case ObjectSide::below: return "below";
    case ObjectSide::above: return "above";
  }
  return "unknown";
}

const char* to_string(RelativeAreaError e) {
  switch (e) {
    case RelativeAreaError::none: return "none";
    case RelativeAreaError::empty_image: return "empty_image";
    case RelativeAreaError::odd_size: return "odd_size";
    case RelativeAreaError::no_contour: return "no_contour";
  }
  return "unknown";
}

namespace {

// The image seen in the book's frame (object left of a vertical contour): canonical pixel
// (i, j), i across the contour from the object side, j along it from the top, lives at
// origin + i·step_i + j·step_j. Each variant of ObjectSide is a rotation by k·90°.
struct CanonicalView {
  const std::uint8_t* origin;
  std::ptrdiff_t step_i;
  std::ptrdiff_t step_j;
  int ni;  // x_s of the book's frame
  int nj;  // y_s of the book's frame

  bool obj(int i, int j, std::uint8_t threshold) const {
    return origin[i * step_i + j * step_j] < threshold;  // (3.13)
  }
};

// Object pixels (I < threshold) among n pixels spaced `step` bytes apart; the contiguous case
// is a plain loop the compiler can vectorise.
std::int32_t count_objects(const std::uint8_t* p, std::ptrdiff_t step, int n, std::uint8_t threshold) {
  std::int32_t c = 0;
  if (step == 1) {
    for (int i = 0; i < n; ++i) c += p[i] < threshold ? 1 : 0;
  } else {
    for (int i = 0; i < n; ++i) c += p[i * step] < threshold ? 1 : 0;
  }
  return c;
}

CanonicalView canonical(const ImageView& img, ObjectSide side) {
  const int w = img.width(), h = img.height();
  const std::ptrdiff_t s = img.stride();
  const std::uint8_t* d = img.data();
  switch (side) {
    case ObjectSide::right:  // rotated by 180°
      return {d + (h - 1) * s + (w - 1), -1, -s, w, h};
    case ObjectSide::below:  // canonical x = image up, canonical y = image left
      return {d + (h - 1) * s, -s, 1, h, w};
    case ObjectSide::above:  // canonical x = image down, canonical y = image right
      return {d + (w - 1), s, -1, h, w};
    case ObjectSide::left:
    default:
      return {d, 1, s, w, h};
  }
}

}  // namespace

Result<RelativeAreaContour, RelativeAreaError> relative_area_contour(const ImageView& image,
                                                                     const RelativeAreaConfig& config) {
  if (image.empty()) return RelativeAreaError::empty_image;
  if (image.width() % 2 != 0 || image.height() % 2 != 0) return RelativeAreaError::odd_size;
  const CanonicalView cv = canonical(image, config.side);
  const std::uint8_t thr = config.threshold;

  // First pass: object pixels in the top and bottom halves of the canonical frame.
  std::int32_t top = 0, bottom = 0;
  const int half_j = cv.nj / 2;
  for (int j = 0; j < cv.nj; ++j) {
    const std::int32_t row = count_objects(cv.origin + j * cv.step_j, cv.step_i, cv.ni, thr);
    (j < half_j ? top : bottom) += row;
  }
  const std::int32_t n_obj = top + bottom;
  const std::int32_t n_all = cv.ni * cv.nj;
  if (n_obj == 0 || n_obj == n_all) return RelativeAreaError::no_contour;

  RelativeAreaContour r;
  r.x_s = cv.ni;
  r.y_s = cv.nj;
  r.t_ra = n_obj - (n_all - n_obj);  // (A.20)
  r.ys_ra = top - bottom;            // (A.22)
  const double x_p = static_cast<double>(r.t_ra) / (2.0 * cv.nj);  // (3.15), (A.21)
  const double y_s = cv.nj;
  const double theta = -std::atan(4.0 / (y_s * y_s) * r.ys_ra);  // (3.16), (A.23)

  // Second pass: SXS_ra about the column through the contour's centre. (A.24)
  int split = static_cast<int>(std::floor(0.5 * cv.ni + x_p));
  split = split < 0 ? 0 : (split > cv.ni ? cv.ni : split);
  std::int32_t left_obj = 0;
  for (int j = 0; j < cv.nj; ++j) left_obj += count_objects(cv.origin + j * cv.step_j, cv.step_i, split, thr);
  r.sxs_ra = -(left_obj - (n_obj - left_obj));
  // (A.27)/(A.28) with SXS_ra (the printed (A.28) writes XS_ra; (3.17) flips the sign of its
  // first sum; see docs/vision.md).
  r.symmetry_residual =
      r.sxs_ra - std::fabs(static_cast<double>(r.ys_ra)) + (cv.ni + 2.0 * x_p) * cv.nj / 2.0;
  r.symmetry_threshold = config.symmetry_factor * cv.nj;
  r.point_symmetric = std::fabs(r.symmetry_residual) < r.symmetry_threshold;
  r.crosses_expected_sides = cv.obj(0, 0, thr) && cv.obj(0, cv.nj - 1, thr) &&
                             !cv.obj(cv.ni - 1, 0, thr) && !cv.obj(cv.ni - 1, cv.nj - 1, thr);

  // Back from the canonical frame to the image's x_p (right) / y_p (up) axes.
  switch (config.side) {
    case ObjectSide::left: r.offset = x_p; break;
    case ObjectSide::right: r.offset = -x_p; break;
    case ObjectSide::below: r.offset = x_p; break;
    case ObjectSide::above: r.offset = -x_p; break;
  }
  r.theta = theta;
  return r;
}

Result<SignedAreas, RelativeAreaError> signed_areas(const ImageView& image, std::uint8_t threshold) {
  if (image.empty()) return RelativeAreaError::empty_image;
  if (image.width() % 2 != 0 || image.height() % 2 != 0) return RelativeAreaError::odd_size;
  const int hw = image.width() / 2, hh = image.height() / 2;
  std::int32_t q_tl = 0, q_tr = 0, q_bl = 0, q_br = 0;
  for (int v = 0; v < image.height(); ++v) {
    const std::uint8_t* p = image.row(v);
    const std::int32_t l = count_objects(p, 1, hw, threshold);
    const std::int32_t rr = count_objects(p + hw, 1, image.width() - hw, threshold);
    if (v < hh) {
      q_tl += l;
      q_tr += rr;
    } else {
      q_bl += l;
      q_br += rr;
    }
  }
  SignedAreas a;
  a.xs_ra = -((q_tl + q_bl) - (q_tr + q_br));  // (A.29)
  a.ys_ra = (q_tl + q_tr) - (q_bl + q_br);     // (A.30)
  a.xys_ra = -q_tl - q_br + q_bl + q_tr;       // (A.31)
  a.object_pixels = q_tl + q_tr + q_bl + q_br;
  return a;
}

double min_measurable_angle(int y_s) {
  const double ys = y_s;
  return std::atan(4.0 / (ys * ys));  // (3.16) with |YS_ra| = 1
}

}  // namespace visforce::vision
