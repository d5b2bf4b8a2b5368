#include "vision/alignment_features.hpp"

#include <array>
#include <cmath>
#include <span>

#include "core/least_squares.hpp"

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

const char* to_string(EdgeMethod m) {
  switch (m) {
    case EdgeMethod::relative_area: return "relative_area";
    case EdgeMethod::isef_lines: return "isef_lines";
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

// The edge in one window by ISEF on every other line across it and an OLS line through the
// sub-pixel points: (3.18), (3.19). `vertical`: the edge runs along the window's rows' normal
// (left/right edges, rows scanned); else columns are scanned. `rising`: the grey level rises
// along the scan direction (u or v increasing). Same conventions as RelativeAreaContour: a
// vertical edge is x_p = tan(-θ)·y_p + offset, a horizontal one y_p = tan(θ)·x_p + offset, in
// the window's image-plane coordinates (origin at its centre, x right, y up).
bool isef_edge(const ImageView& w, bool vertical, bool rising, const IsefConfig& isef, double& offset, double& theta) {
  const int n = w.width();  // square window
  std::array<float, kMaxEdgeWindow> line{};
  std::array<double, kMaxEdgeWindow / 2> along{}, across{};
  IsefConfig cfg = isef;
  cfg.polarity = rising ? EdgePolarity::dark_to_bright : EdgePolarity::bright_to_dark;
  const double c = 0.5 * (n - 1);
  int found = 0, lines = 0;
  for (int k = 1; k < n; k += 2, ++lines) {
    for (int j = 0; j < n; ++j) line[static_cast<std::size_t>(j)] = vertical ? w.at(j, k) : w.at(k, j);
    const EdgeResult e = locate_edge(std::span<const float>(line.data(), static_cast<std::size_t>(n)), cfg);
    if (!e.ok()) continue;
    const auto i = static_cast<std::size_t>(found++);
    if (vertical) {  // x_p as a function of y_p
      across[i] = e.edge.position - c;
      along[i] = c - k;
    } else {  // y_p as a function of x_p
      across[i] = c - e.edge.position;
      along[i] = k - c;
    }
  }
  if (2 * found < lines) return false;
  const auto fit = fit_line_ols(std::span<const double>(across.data(), static_cast<std::size_t>(found)),
                                std::span<const double>(along.data(), static_cast<std::size_t>(found)));
  if (!fit.ok()) return false;
  offset = fit->b;
  theta = vertical ? contour_angle(*fit) : std::atan(fit->a);
  return true;
}

}  // namespace

Result<RectangleFeatures, AlignmentError> rectangle_features(const ImageView& image, const RectangleConfig& config) {
  if (image.empty()) return AlignmentError::empty_image;
  if (config.window < 4 || config.window % 2 != 0) return AlignmentError::invalid_argument;
  if (config.edge_method == EdgeMethod::isef_lines && config.window > kMaxEdgeWindow) {
    return AlignmentError::invalid_argument;
  }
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
  RectangleFeatures f;
  f.areas = *areas;
  double off_l = 0.0, off_r = 0.0, off_t = 0.0, off_b = 0.0;
  if (config.edge_method == EdgeMethod::isef_lines) {
    // Left edge: bright to dark along u; right: dark to bright; top: bright to dark along v
    // (downwards); bottom: dark to bright.
    if (!isef_edge(wl.view, true, false, config.isef, off_l, f.alpha1) ||
        !isef_edge(wr.view, true, true, config.isef, off_r, f.alpha2) ||
        !isef_edge(wb.view, false, true, config.isef, off_b, f.beta1) ||
        !isef_edge(wt.view, false, false, config.isef, off_t, f.beta2)) {
      return AlignmentError::edge_not_measured;
    }
  } else {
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
    f.alpha1 = l->theta;
    f.alpha2 = r->theta;
    f.beta1 = b->theta;
    f.beta2 = t->theta;
    off_l = l->offset;
    off_r = r->offset;
    off_t = t->offset;
    off_b = b->offset;
  }
  f.delta_alpha = f.alpha1 - f.alpha2;  // (5.1)
  f.delta_beta = f.beta1 - f.beta2;     // (5.2)
  f.x_left = wl.centre_x_p + off_l;
  f.x_right = wr.centre_x_p + off_r;
  f.y_top = wt.centre_y_p + off_t;
  f.y_bottom = wb.centre_y_p + off_b;
  f.w_p = f.x_right - f.x_left;
  f.h_p = f.y_top - f.y_bottom;
  return f;
}

}  // namespace visforce::vision
