#include "scene_render.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace visforce::skills::test {

vision::test::TestImage render_scene(const Pose& T_abs_cam, const vision::CameraIntrinsics& cam, int width,
                                     int height, const WorldSdf& sdf, double plane_z,
                                     const vision::test::RenderOptions& options) {
  const Mat3 R = T_abs_cam.linear();
  const Vec3 o = T_abs_cam.translation();
  auto pixel_sdf = [=](double u, double v) {
    const double x_p = u - cam.c_x, y_p = cam.c_y - v;
    // Ray direction in the camera: through (x_p μ, y_p μ) on the image plane at z = −f. (3.22)
    const Vec3 d = R * Vec3(x_p * cam.mu_p, y_p * cam.mu_p, -cam.f);
    if (std::abs(d.z()) < 1e-12) return std::numeric_limits<double>::infinity();
    const double t = (plane_z - o.z()) / d.z();
    if (t <= 0.0) return std::numeric_limits<double>::infinity();
    const Vec3 P = o + t * d;
    const double px_per_mm = 1.0 / (cam.mu_p * t);  // depth along the axis is t·f
    return sdf(P.x(), P.y()) * px_per_mm;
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
