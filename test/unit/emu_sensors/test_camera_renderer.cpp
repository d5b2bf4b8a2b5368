// Camera models and the renderer's geometry against the pinhole computed independently here.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "core/units.hpp"
#include "no_allocation.hpp"
#include "sensors/camera_renderer.hpp"

namespace visforce::emu {
namespace {

TEST(CameraModels, AheadMountingMatchesTsaisProjection) {
  const HandEye he = ahead_mounting_e3();
  const CameraIntrinsics& c = he.intrinsics;
  Mat3 R;  // as printed in Appendix E.3
  R << -0.01923, 0.99979, -0.00634, 0.99981, 0.01928, 0.00173, 0.00185, -0.00630, -0.99997;
  const Vec3 T(51.178, -1.877, 218.613);
  // A point on the optical axis 300 mm ahead of the camera lands on the principal point, and
  // it lies ahead in Tsai's frame too (z out of the camera).
  const Vec3 p_ee = he.T_ee_cam * Vec3(0.0, 0.0, -300.0);
  Vec2 uv;
  ASSERT_TRUE(project(c, he.T_ee_cam.inverse() * p_ee, uv));
  EXPECT_NEAR(uv.x(), 255.9, 1e-9);
  EXPECT_NEAR(uv.y(), 256.0, 1e-9);
  const Vec3 p_tsai = R * p_ee + T;
  EXPECT_NEAR(p_tsai.z(), 300.0, 0.05);
  EXPECT_NEAR(p_tsai.head<2>().norm(), 0.0, 0.05);
  // Tsai's pinhole (x right, y down, z forward): u = C_x + f·x/(μ z), v = C_y + f·y/(μ z).
  for (const Vec3& q : {Vec3(0, 0, 0), Vec3(20, -30, 5), Vec3(-40, 10, -20), Vec3(60, 60, 10)}) {
    const Vec3 t = R * q + T;
    const double u = 255.9 + 6.146 * t.x() / (0.011 * t.z());
    const double v = 256.0 + 6.146 * t.y() / (0.011 * t.z());
    ASSERT_TRUE(project(c, he.T_ee_cam.inverse() * q, uv));
    EXPECT_NEAR(uv.x(), u, 0.02) << q.transpose();
    EXPECT_NEAR(uv.y(), v, 0.02) << q.transpose();
  }
  // The end-effector origin is seen 130 px to the right of the centre (the tool beside the
  // optical axis), and the camera looks along its −z.
  ASSERT_TRUE(project(c, he.T_ee_cam.inverse() * Vec3::Zero(), uv));
  EXPECT_NEAR(uv.x(), 255.9 + 6.146 * 51.178 / (0.011 * 218.613), 0.05);
}

TEST(CameraModels, LateralMountingAndScales) {
  const HandEye he = lateral_mounting_e4();
  EXPECT_NEAR(he.T_ee_cam.linear().determinant(), 1.0, 1e-12);
  EXPECT_NEAR(he.intrinsics.f_mm, 6.192, 0);
  // §6.5.1: ~3 px/mm at ~200 mm; §7.4: ~5.6 px/mm at ~100 mm.
  EXPECT_NEAR(pixels_per_mm(sony_xc77(), 186.4), 3.0, 0.01);
  EXPECT_NEAR(pixels_per_mm(sony_xc77(), 99.8), 5.6, 0.01);
  EXPECT_NEAR(sony_xc55bb().mu_mm, 0.0074, 0);
  EXPECT_NEAR(sony_xc55bb().frame_rate_hz, 30.0, 0);
}

TEST(PixelCoverage, MatchesFineIntegration) {
  for (const Vec3& c : {Vec3(0.1, 1.0, 0.0), Vec3(-0.3, 0.7, 0.7), Vec3(0.2, -0.5, 0.9),
                        Vec3(0.6, 1.0, 1.0), Vec3(-0.05, 0.3, -1.0), Vec3(2.0, 1.0, 1.0)}) {
    const int n = 1000;
    double inside = 0;
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j < n; ++j) {
        const double x = (i + 0.5) / n - 0.5, y = (j + 0.5) / n - 0.5;
        if (c(0) + c(1) * x + c(2) * y < 0) inside += 1;
      }
    }
    EXPECT_NEAR(pixel_coverage(c(0), c(1), c(2)), inside / (n * n), 2e-3) << c.transpose();
  }
}

// Camera straight above the wp origin at height H, image x along wp x, y along wp y.
Pose camera_above(double x, double y, double H) {
  return make_pose(Mat3::Identity(), Vec3(x, y, H));
}

// Sub-pixel crossing of a row: the number of dark pixels counted from the left (the object on
// the left), as the left edge of the window plus the dark area.
double crossing(const std::vector<std::uint8_t>& img, int w, int row, int u0, double bg, double obj) {
  double dark = 0;
  for (int j = 0; j < w; ++j) dark += (bg - img[row * w + j]) / (bg - obj);
  return u0 - 0.5 + dark;
}

TEST(CameraRenderer, StraightEdgeLandsWhereThePinholeSays) {
  const CameraIntrinsics cam = sony_xc77();
  // A big marker whose right side x = 10 (wp) is the edge; the object lies at x < 10.
  Workpiece wp = rectangle_marker(400.0, 400.0);
  PlanarScene scene(200.0, true);
  scene.add(wp, make_pose(Mat3::Identity(), Vec3(-190.0, 0.0, 0.0)));
  RenderSettings rs;
  rs.noise_sigma = 0.0;
  CameraRenderer r(cam, rs);
  const ImageWindow win = ImageWindow::centred(cam, 128, 128);
  std::vector<std::uint8_t> img(128 * 128);
  const double H = 200.0;
  r.render(scene, camera_above(3.3, 0.0, H), win, img.data(), 128);
  // Pinhole: the edge is 10 − 3.3 mm to the right of the optical axis at depth H.
  const double u_edge = cam.cx + cam.f_mm * (10.0 - 3.3) / (cam.mu_mm * H);
  for (int row : {0, 17, 64, 127}) {
    EXPECT_NEAR(crossing(img, 128, row, win.u0, 200.0, 40.0), u_edge, 0.01) << row;
  }
}

TEST(CameraRenderer, TiltedEdgeAndTiltedCamera) {
  const CameraIntrinsics cam = sony_xc77();
  Workpiece wp = rectangle_marker(400.0, 400.0, 0.0);
  PlanarScene scene(200.0, false);
  // Edge through the point (5, 0) at 20° from the wp y axis; object on its left.
  const double ang = 20.0 * kPi / 180.0;
  const Pose T_abs_wp = make_pose(rot_z(ang), Vec3(5.0, 0.0, 0.0)) *
                        make_pose(Mat3::Identity(), Vec3(-200.0, 0.0, 0.0));
  scene.add(wp, T_abs_wp);
  RenderSettings rs;
  rs.noise_sigma = 0.0;
  CameraRenderer r(cam, rs);
  const ImageWindow win = ImageWindow::centred(cam, 128, 128);
  std::vector<std::uint8_t> img(128 * 128);
  // A camera 150 mm up, tilted 10° about its x axis.
  const Pose T_abs_cam = make_pose(rot_x(10.0 * kPi / 180.0), Vec3(0.0, -20.0, 150.0));
  r.render(scene, T_abs_cam, win, img.data(), 128);
  // Expected crossing per row: project two points of the edge line, intersect with the row.
  Vec2 a, b;
  const Vec3 dir(-std::sin(ang), std::cos(ang), 0.0);
  ASSERT_TRUE(project(cam, T_abs_cam.inverse() * (Vec3(5, 0, 0) - 30.0 * dir), a));
  ASSERT_TRUE(project(cam, T_abs_cam.inverse() * (Vec3(5, 0, 0) + 30.0 * dir), b));
  for (int row : {5, 40, 64, 100, 122}) {
    const double v = win.v0 + row;
    const double u = a.x() + (b.x() - a.x()) * (v - a.y()) / (b.y() - a.y());
    EXPECT_NEAR(crossing(img, 128, row, win.u0, 200.0, 40.0), u, 0.01) << row;
  }
}

TEST(CameraRenderer, InterlacedFieldsShowTheMotion) {
  const CameraIntrinsics cam = sony_xc77();
  Workpiece wp = rectangle_marker(400.0, 400.0);
  PlanarScene scene(200.0, false);
  scene.add(wp, make_pose(Mat3::Identity(), Vec3(-200.0, 0.0, 0.0)));  // edge at x = 0
  RenderSettings rs;
  rs.noise_sigma = 0.0;
  CameraRenderer r(cam, rs);
  const ImageWindow win = ImageWindow::centred(cam, 128, 128);
  std::vector<std::uint8_t> img(128 * 128);
  // Moving +x at 50 mm/s: 1 mm between the fields.
  r.render_interlaced(scene, camera_above(0.0, 0.0, 200.0), camera_above(1.0, 0.0, 200.0), win,
                      img.data(), 128);
  const double scale = cam.f_mm / (cam.mu_mm * 200.0);
  const int even_row = (win.v0 % 2 == 0) ? 10 : 11;
  EXPECT_NEAR(crossing(img, 128, even_row, win.u0, 200, 40), cam.cx, 0.01);
  EXPECT_NEAR(crossing(img, 128, even_row + 1, win.u0, 200, 40), cam.cx - scale, 0.01);
}

TEST(CameraRenderer, VisibleWallWidensTheSilhouette) {
  const CameraIntrinsics cam = sony_xc77();
  Workpiece wp = rectangle_marker(400.0, 400.0);
  wp.height = 30.0;
  wp.grey_wall = 40.0;
  PlanarScene scene(200.0, true);
  scene.add(wp, make_pose(Mat3::Identity(), Vec3(-200.0, 0.0, 0.0)));  // wall x = 0, z 0..30
  RenderSettings rs;
  rs.noise_sigma = 0.0;
  CameraRenderer r(cam, rs);
  const ImageWindow win = ImageWindow::centred(cam, 128, 128);
  std::vector<std::uint8_t> img(128 * 128);
  // Camera 230 mm above the table, 8 mm on the free side: it sees the wall down to the table.
  r.render(scene, camera_above(8.0, 0.0, 230.0), win, img.data(), 128);
  const double k = cam.f_mm / cam.mu_mm;
  const double u_bottom = cam.cx + k * (0.0 - 8.0) / 230.0;  // wall foot, table level
  EXPECT_NEAR(crossing(img, 128, 64, win.u0, 200, 40), u_bottom, 0.01);
  // Without walls: the top edge at depth 200.
  PlanarScene flat(200.0, false);
  flat.add(wp, make_pose(Mat3::Identity(), Vec3(-200.0, 0.0, 0.0)));
  r.render(flat, camera_above(8.0, 0.0, 230.0), win, img.data(), 128);
  EXPECT_NEAR(crossing(img, 128, 64, win.u0, 200, 40), cam.cx + k * (-8.0) / 200.0, 0.01);
}

TEST(CameraRenderer, NoiseIsSeededGaussianOfTheGivenSigma) {
  const CameraIntrinsics cam = sony_xc77();
  Workpiece wp = circle_marker(5.0);
  PlanarScene scene;
  scene.add(wp, make_pose(Mat3::Identity(), Vec3(500.0, 0.0, 0.0)));  // out of view
  RenderSettings rs;
  rs.noise_sigma = 3.0;
  const ImageWindow win = ImageWindow::centred(cam, 256, 256);
  std::vector<std::uint8_t> a(256 * 256), b(256 * 256), c(256 * 256);
  CameraRenderer r1(cam, rs, 7), r2(cam, rs, 7), r3(cam, rs, 8);
  r1.render(scene, camera_above(0, 0, 200), win, a.data(), 256);
  r2.render(scene, camera_above(0, 0, 200), win, b.data(), 256);
  r3.render(scene, camera_above(0, 0, 200), win, c.data(), 256);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
  double m = 0, m2 = 0;
  for (auto g : a) m += g, m2 += double(g) * g;
  m /= a.size();
  const double sd = std::sqrt(m2 / a.size() - m * m);
  EXPECT_NEAR(m, 200.0, 0.05);
  EXPECT_NEAR(sd, std::sqrt(9.0 + 1.0 / 12.0), 0.05);  // plus rounding to integers
  // Gaussian tails: an integer grey beyond ±6 (±9) means |n| > 6.5/3 (9.5/3) σ, which a normal
  // variable exceeds with probability erfc(2.1667/√2) = 3.03 % (erfc(3.1667/√2) = 0.154 %).
  double beyond2 = 0, beyond3 = 0;
  for (auto g : a) beyond2 += std::abs(g - 200.0) > 6.0, beyond3 += std::abs(g - 200.0) > 9.0;
  EXPECT_NEAR(beyond2 / a.size(), std::erfc(6.5 / 3.0 / std::sqrt(2.0)), 0.002);
  EXPECT_NEAR(beyond3 / a.size(), std::erfc(9.5 / 3.0 / std::sqrt(2.0)), 0.0005);
}

TEST(CameraRenderer, ToolDiscAndDoorEdge) {
  const CameraIntrinsics cam = sony_xc77();
  PlanarScene empty;
  RenderSettings rs;
  rs.noise_sigma = 0.0;
  CameraRenderer r(cam, rs);
  const ImageWindow win = ImageWindow::centred(cam, 128, 128);
  std::vector<std::uint8_t> img(128 * 128);
  ToolDisc tool;
  tool.T_abs_tool = make_pose(Mat3::Identity(), Vec3(0.0, 0.0, 0.0));
  tool.radius = 5.0;
  r.render(empty, camera_above(0, 0, 150.0), win, img.data(), 128, &tool);
  double dark = 0;
  for (auto g : img) dark += (200.0 - g) / (200.0 - 25.0);
  const double k = cam.f_mm / (cam.mu_mm * 150.0);
  EXPECT_NEAR(dark, kPi * 25.0 * k * k, 0.002 * kPi * 25.0 * k * k);
  // The door's edge x = 0 seen from 200 mm above the crest: at the image centre column.
  const DoorSurface door = DoorSurface::car_door(1000.0);
  DoorScene ds(door, Pose::Identity());
  r.render(ds, make_pose(rot_z(kPi), Vec3(0.0, 0.0, 200.0)), win, img.data(), 128);
  // Camera turned 180° about z: image x = −door x, so the door (x > 0) is on the image left.
  EXPECT_NEAR(crossing(img, 128, 64, win.u0, 200.0, 40.0), cam.cx, 0.01);
}

TEST(CameraRenderer, RenderDoesNotAllocate) {
  const CameraIntrinsics cam = sony_xc77();
  const Workpiece wp = sine_plate_e1();
  PlanarScene scene;
  scene.add(wp, Pose::Identity());
  CameraRenderer r(cam);
  const ImageWindow win = ImageWindow::centred(cam, 128, 128);
  std::vector<std::uint8_t> img(128 * 128);
  EXPECT_NO_ALLOCATION(r.render(scene, camera_above(0.0, 12.5, 230.0), win, img.data(), 128));
  // Both sides of the sine edge are in view.
  int dark = 0;
  for (auto g : img) dark += g < 120;
  EXPECT_GT(dark, 2000);
  EXPECT_LT(dark, 128 * 128 - 2000);
}

}  // namespace
}  // namespace visforce::emu
