#include "vision/alignment_features.hpp"

namespace visforce::vision {

const char* to_string(AlignmentError e) {
  switch (e) {
    case AlignmentError::none: return "none";
    case AlignmentError::empty_image: return "empty_image";
    case AlignmentError::no_object: return "no_object";
    case AlignmentError::edge_out_of_view: return "edge_out_of_view";
    case AlignmentError::edge_not_measured: return "edge_not_measured";
    case AlignmentError::invalid_argument: return "invalid_argument";
  }
  return "unknown";
}

Result<Centroid, AlignmentError> centroid(const ImageView& image, std::uint8_t threshold) {
  if (image.empty()) return AlignmentError::empty_image;
  std::int64_t su = 0, sv = 0;
  std::int32_t n = 0;
  for (int v = 0; v < image.height(); ++v) {
    const std::uint8_t* p = image.row(v);
    std::int32_t row_n = 0;
    std::int64_t row_su = 0;
    for (int u = 0; u < image.width(); ++u) {
      if (p[u] < threshold) {
        ++row_n;
        row_su += u;
      }
    }
    n += row_n;
    su += row_su;
    sv += static_cast<std::int64_t>(row_n) * v;
  }
  if (n == 0) return AlignmentError::no_object;
  Centroid c;
  c.u = static_cast<double>(su) / n;
  c.v = static_cast<double>(sv) / n;
  c.pixels = n;
  return c;
}

Result<ObjectExtent, AlignmentError> object_extent(const ImageView& image, std::uint8_t threshold) {
  if (image.empty()) return AlignmentError::empty_image;
  ObjectExtent e;
  e.u_min = image.width();
  e.v_min = image.height();
  e.u_max = -1;
  e.v_max = -1;
  for (int v = 0; v < image.height(); ++v) {
    const std::uint8_t* p = image.row(v);
    for (int u = 0; u < image.width(); ++u) {
      if (p[u] >= threshold) continue;
      e.u_min = u < e.u_min ? u : e.u_min;
      e.u_max = u > e.u_max ? u : e.u_max;
      e.v_min = v < e.v_min ? v : e.v_min;
      e.v_max = v > e.v_max ? v : e.v_max;
    }
  }
  if (e.u_max < 0) return AlignmentError::no_object;
  e.width = e.u_max - e.u_min + 1;
  e.height = e.v_max - e.v_min + 1;
  e.delta_h = e.width - e.height;
  return e;
}

namespace {

struct EdgeWindow {
  ImageView view;
  double centre_x_p;  // the window's centre in image-plane coordinates
  double centre_y_p;
};

// A win×win window centred on pixel (u, v), in image-plane coordinates of the whole image.
bool edge_window(const ImageView& img, int u, int v, int win, double c_x, double c_y, EdgeWindow& out) {
  const int u0 = u - win / 2, v0 = v - win / 2;
  if (u0 < 0 || v0 < 0 || u0 + win > img.width() || v0 + win > img.height()) return false;
  out.view = img.window(u0, v0, win, win);
  out.centre_x_p = (u0 + 0.5 * (win - 1)) - c_x;
  out.centre_y_p = c_y - (v0 + 0.5 * (win - 1));
  return true;
}

}  // namespace

Result<RectangleFeatures, AlignmentError> rectangle_features(const ImageView& image, const RectangleConfig& config) {
  if (image.empty()) return AlignmentError::empty_image;
  if (config.window < 4 || config.window % 2 != 0) return AlignmentError::invalid_argument;
  const auto areas = signed_areas(image, config.threshold);
  if (!areas) return areas.error() == RelativeAreaError::odd_size ? AlignmentError::invalid_argument
                                                                  : AlignmentError::empty_image;
  if (areas->object_pixels == 0) return AlignmentError::no_object;
  const double c_x = config.principal.c_x >= 0.0 ? config.principal.c_x : 0.5 * (image.width() - 1);
  const double c_y = config.principal.c_y >= 0.0 ? config.principal.c_y : 0.5 * (image.height() - 1);
  // Coarse edges: the outermost object pixels on the centre row and the centre column.
  const int vr = image.height() / 2, uc = image.width() / 2;
  int left = -1, right = -1, top = -1, bottom = -1;
  for (int u = 0; u < image.width(); ++u) {
    if (image.at(u, vr) < config.threshold) {
      if (left < 0) left = u;
      right = u;
    }
  }
  for (int v = 0; v < image.height(); ++v) {
    if (image.at(uc, v) < config.threshold) {
      if (top < 0) top = v;
      bottom = v;
    }
  }
  if (left < 0 || top < 0) return AlignmentError::no_object;
  EdgeWindow wl, wr, wt, wb;
  const int win = config.window;
  // Centre each window on the boundary between the last object and first environment pixel.
  if (!edge_window(image, left, vr, win, c_x, c_y, wl) || !edge_window(image, right + 1, vr, win, c_x, c_y, wr) ||
      !edge_window(image, uc, top, win, c_x, c_y, wt) || !edge_window(image, uc, bottom + 1, win, c_x, c_y, wb)) {
    return AlignmentError::edge_out_of_view;
  }
  RelativeAreaConfig rc;
  rc.threshold = config.threshold;
  rc.side = ObjectSide::right;  // left edge: the rectangle lies to its right
  const auto l = relative_area_contour(wl.view, rc);
  rc.side = ObjectSide::left;
  const auto r = relative_area_contour(wr.view, rc);
  rc.side = ObjectSide::below;  // top edge
  const auto t = relative_area_contour(wt.view, rc);
  rc.side = ObjectSide::above;  // bottom edge
  const auto b = relative_area_contour(wb.view, rc);
  if (!l || !r || !t || !b) return AlignmentError::edge_not_measured;
  RectangleFeatures f;
  f.areas = *areas;
  f.alpha1 = l->theta;
  f.alpha2 = r->theta;
  f.beta1 = b->theta;
  f.beta2 = t->theta;
  f.delta_alpha = f.alpha1 - f.alpha2;  // (5.1)
  f.delta_beta = f.beta1 - f.beta2;     // (5.2)
  f.x_left = wl.centre_x_p + l->offset;
  f.x_right = wr.centre_x_p + r->offset;
  f.y_top = wt.centre_y_p + t->offset;
  f.y_bottom = wb.centre_y_p + b->offset;
  f.w_p = f.x_right - f.x_left;
  f.h_p = f.y_top - f.y_bottom;
  return f;
}

}  // namespace visforce::vision
