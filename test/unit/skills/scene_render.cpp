#include "scene_render.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace visforce::skills::test {

vision::test::TestImage render_scene(const Pose& T_abs_cam, const vision::CameraIntrinsics& cam, int width,
                                     int height, const WorldSdf& sdf, double plane_z,
                                     const vision::test::RenderOptions& options) {
  // Scalars rather than Eigen expressions: this runs some 10⁵ times per image, and the
  // sanitizer builds (-O1) keep Eigen's temporaries.
  const Mat3 R = T_abs_cam.linear();
  const double r00 = R(0, 0), r01 = R(0, 1), r02 = R(0, 2), r10 = R(1, 0), r11 = R(1, 1), r12 = R(1, 2);
  const double r20 = R(2, 0), r21 = R(2, 1), r22 = R(2, 2);
  const double ox = T_abs_cam.translation().x(), oy = T_abs_cam.translation().y();
  const double oz = T_abs_cam.translation().z();
  const double mu = cam.mu_p, f = cam.f, cx = cam.c_x, cy = cam.c_y;
  auto pixel_sdf = [=, &sdf](double u, double v) {
    // Ray direction in the camera: through (x_p μ, y_p μ) on the image plane at z = −f. (3.22)
    const double a = (u - cx) * mu, b = (cy - v) * mu;
    const double dz = r20 * a + r21 * b - r22 * f;
    if (std::abs(dz) < 1e-12) return std::numeric_limits<double>::infinity();
    const double t = (plane_z - oz) / dz;
    if (t <= 0.0) return std::numeric_limits<double>::infinity();
    const double px = ox + t * (r00 * a + r01 * b - r02 * f);
    const double py = oy + t * (r10 * a + r11 * b - r12 * f);
    const double px_per_mm = 1.0 / (mu * t);  // depth along the axis is t·f
    return sdf(px, py) * px_per_mm;
  };
  return vision::test::render(width, height, pixel_sdf, options);
}

WorldSdf world_polygon(std::vector<std::pair<double, double>> v) {
  // Per edge: a point and the outward unit normal of a counter-clockwise edge, (ey, −ex)/L,
  // computed once (the renderer evaluates the function some 10⁵ times per image).
  struct Edge {
    double x0, y0, nx, ny;
  };
  std::vector<Edge> edges;
  for (std::size_t i = 0; i < v.size(); ++i) {
    const auto [x0, y0] = v[i];
    const auto [x1, y1] = v[(i + 1) % v.size()];
    const double ex = x1 - x0, ey = y1 - y0, L = std::hypot(ex, ey);
    edges.push_back({x0, y0, ey / L, -ex / L});
  }
  return [edges](double x, double y) {
    double d = -std::numeric_limits<double>::infinity();
    for (const Edge& e : edges) d = std::max(d, (x - e.x0) * e.nx + (y - e.y0) * e.ny);
    return d;
  };
}

}  // namespace visforce::skills::test
