#pragma once
// The contour models of Appendix B, as host-side analysis code for `visforce contour-fit` (the
// job of the book's CFGUI): each model is fitted to an ordered set of contour points and
// evaluated at every point, giving a profile of position, tangent angle θ and curvature κ
// against the arc length s. Conventions follow the tangent model of the firmware: θ is the
// angle of the tangent from the y axis, counter-clockwise, and κ = dθ/ds with s increasing
// along the point order (so a contour travelled counter-clockwise has κ > 0).
#include <optional>
#include <string>
#include <vector>

#include "vision/image.hpp"
#include "vision/isef.hpp"

namespace visforce::contour_fit {

struct Point {
  double x = 0.0;
  double y = 0.0;
};

enum class Model {
  tangent,               ///< local TLS lines and least-squares κ over m tangents (B.1)–(B.3)
  conic,                 ///< full second-order function, least squares (B.4)
  interp_polynomial,     ///< interpolating polynomial of degree w-1 on sliding windows (B.5)
  cubic_polynomial,      ///< third-order least-squares polynomial on sliding windows (B.6)
  natural_spline,        ///< natural interpolating cubic spline x(y) (B.7)–(B.9)
  hermite_spline,        ///< smoothed Hermite cubic spline x(y), Späth-style slopes (B.10)
  param_cubic,           ///< parameterised cubic polynomials ξ(w), η(w), arc-length w (B.12)/(B.13)
  param_natural_spline,  ///< parameterised natural splines (B.12)/(B.13)
  param_hermite_spline,  ///< parameterised smoothed Hermite splines (B.12)/(B.13)
};

const char* to_string(Model m);
std::optional<Model> model_from_string(const std::string& name);
std::vector<Model> all_models();

struct FitOptions {
  int tangent_points = 9;     ///< n points per tangent (§3.7: 7–11)
  int curvature_tangents = 9; ///< m tangents per curvature estimate (3.21)
  int window = 8;             ///< points per local polynomial (the book's Fig. 3.32 uses 8)
  bool chord_length = true;   ///< w by (B.13) (arc-length approximation), else w = 0..n-1
};

/// One evaluated sample of a model.
struct ProfileSample {
  int index = 0;       ///< the data point it belongs to
  double s = 0.0;      ///< arc length of the data polyline at that point
  double x = 0.0;      ///< model position
  double y = 0.0;
  double theta = 0.0;  ///< rad
  double kappa = 0.0;  ///< 1/length unit of the points
  bool valid = false;  ///< false where the model is not defined (window off the data, no root)
};

struct Profile {
  Model model = Model::tangent;
  std::vector<ProfileSample> samples;
  std::string note;  ///< why a model failed, if it did
};

/// Fits `model` to the ordered points and evaluates it at each point.
Profile fit_profile(const std::vector<Point>& points, Model model, const FitOptions& options = {});

/// Summary statistics of a profile against a circle (centre, radius) the points came from:
/// RMS of the radial position error, of the tangent angle error and of the relative curvature
/// error (κ - κ_true)/κ_true over the valid samples.
struct CircleComparison {
  int valid = 0;
  double position_rms = 0.0;
  double theta_rms = 0.0;
  double kappa_rel_rms = 0.0;
  double kappa_mean = 0.0;
};

/// Only samples with first_index <= index <= last_index count (to compare models on the same
/// stretch of contour).
CircleComparison compare_with_circle(const Profile& p, double cx, double cy, double radius, bool ccw,
                                     int first_index = 0, int last_index = 1 << 30);

/// Statistics without a known truth: mean and standard deviation of κ over valid samples.
struct KappaStats {
  int valid = 0;
  double mean = 0.0;
  double stddev = 0.0;
};
KappaStats kappa_stats(const Profile& p);

/// Contour points of an image by ISEF on every `row_step`-th row in [v_begin, v_end) (the
/// strongest edge of the configured polarity on each row), in image-plane coordinates relative
/// to the image centre (x right, y up), ordered from the bottom row to the top row.
std::vector<Point> extract_row_points(const vision::ImageView& image, const vision::IsefConfig& isef, int row_step = 2,
                                      int v_begin = 0, int v_end = -1);

/// Arc length of the polyline through the points.
std::vector<double> polyline_arc_length(const std::vector<Point>& points);

}  // namespace visforce::contour_fit
