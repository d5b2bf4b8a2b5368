// The camera renderer's fast path (tessellated outline, pixels shaded only near the projected
// edge) against its reference path (exact closest points on the contour, block culling) on
// fixed poses: straight-down and tilted cameras over the E.1 sine plate, E.2, corners, a random
// outline, markers, edges parallel to the rows, no edge in view, an interlaced moving camera,
// and (through the reference path in both modes) walls, the tool disc and the door. Tolerance
// (docs/emulator.md, "Rendering"): noise-free images differ by at most 1 grey level, in at most
// 0.5 % of the pixels (rounding of values that differ by ~1e-3 grey); with noise the same draws
// land on the same pixels, so the same bound holds.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "core/units.hpp"
#include "outlines/outline_part.hpp"
#include "outlines/random_outline.hpp"
#include "plant/random.hpp"
#include "sensors/camera_renderer.hpp"

namespace visforce::emu {
namespace {

struct Diff {
  int max_abs = 0;
  int count = 0;
};

Diff compare(const std::vector<std::uint8_t>& a, const std::vector<std::uint8_t>& b) {
  Diff d;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const int e = std::abs(int(a[i]) - int(b[i]));
    d.max_abs = std::max(d.max_abs, e);
    d.count += e != 0;
  }
  return d;
}

struct Shot {
  std::string name;
  Pose cam_even, cam_odd;
  bool interlaced = false;
  ImageWindow window{};
  bool centred = true;
  const ToolDisc* tool = nullptr;
  bool expect_fast = true;
};

// Renders one shot with both paths (noise off, then on with one seed) and checks the tolerance.
void check(const RenderScene& scene, const Shot& s) {
  const CameraIntrinsics cam = sony_xc77();
  const ImageWindow win = s.centred ? ImageWindow::centred(cam, 128, 128) : s.window;
  for (double sigma : {0.0, 2.0}) {
    RenderSettings fast, ref;
    fast.noise_sigma = ref.noise_sigma = sigma;
    ref.reference = true;
    CameraRenderer rf(cam, fast, 11), rr(cam, ref, 11);
    std::vector<std::uint8_t> a(static_cast<std::size_t>(win.width * win.height)), b(a.size());
    for (int rep = 0; rep < 2; ++rep) {  // twice: the noise stream must stay in step
      if (s.interlaced) {
        rf.render_interlaced(scene, s.cam_even, s.cam_odd, win, a.data(), win.width, s.tool);
        rr.render_interlaced(scene, s.cam_even, s.cam_odd, win, b.data(), win.width, s.tool);
      } else {
        rf.render(scene, s.cam_odd, win, a.data(), win.width, s.tool);
        rr.render(scene, s.cam_odd, win, b.data(), win.width, s.tool);
      }
      const Diff d = compare(a, b);
      EXPECT_LE(d.max_abs, 1) << s.name << " sigma " << sigma;
      EXPECT_LE(d.count, static_cast<int>(0.005 * a.size())) << s.name << " sigma " << sigma;
      if (sigma == 0.0 && rep == 0) {
        int dark = 0;
        for (auto g : b) dark += g < 120;
        std::printf("  %-34s max |diff| %d, %4d px differ, %5d dark px\n", s.name.c_str(), d.max_abs,
                    d.count, dark);
      }
    }
    EXPECT_EQ(rr.fast_fields(), 0u);
    if (s.expect_fast) {
      EXPECT_EQ(rf.reference_fields(), 0u) << s.name;
    } else {
      EXPECT_EQ(rf.fast_fields(), 0u) << s.name;
    }
  }
}

Pose above(const Vec2& p, double H, double yaw = 0.0) {
  return make_pose(rot_z(yaw), Vec3(p.x(), p.y(), H));
}
Pose tilted(const Vec2& p, double H, double ax, double ay, double yaw) {
  return make_pose(rot_z(yaw) * rot_x(ax) * rot_y(ay), Vec3(p.x(), p.y(), H));
}
Shot single(const std::string& name, const Pose& cam) {
  Shot s;
  s.name = name;
  s.cam_even = s.cam_odd = cam;
  return s;
}

// Shots along an outline: straight down and tilted at several arc lengths, plus its corners.
void along(const Workpiece& wp, const std::string& name, const std::vector<double>& at, double H) {
  PlanarScene scene;
  scene.add(wp, Pose::Identity());
  const Contour& c = wp.outline;
  for (double s : at) {
    const ContourPoint p = c.at_arc_length(s);
    const Vec2 off = p.point + 3.0 * p.normal;
    check(scene, single(name + " down s=" + std::to_string(int(s)), above(off, wp.height + H, 0.4)));
    check(scene, single(name + " tilted s=" + std::to_string(int(s)),
                        tilted(off - 20.0 * p.normal, wp.height + H, 0.2, -0.15, -1.0)));
  }
  for (int i = 0; i < c.segment_count(); ++i) {
    if (c.corner_turn(i) == 0.0) continue;
    const ContourPoint p = c.at_arc_length(c.segment_start(i));
    check(scene, single(name + " corner " + std::to_string(i), above(p.point + Vec2(1.3, -0.7), wp.height + H, 0.1)));
  }
}

TEST(RendererEquality, SinePlateE1) {
  const Workpiece wp = sine_plate_e1();
  PlanarScene scene;
  scene.add(wp, Pose::Identity());
  for (double x : {-75.0, -20.0, 0.0, 37.5, 75.0, 150.0}) {
    const ContourPoint p = wp.outline.closest(Vec2(x, 0.0));
    check(scene, single("E.1 down x=" + std::to_string(int(x)), above(p.point, 230.0, 0.0)));
    check(scene, single("E.1 down yawed x=" + std::to_string(int(x)), above(p.point + Vec2(2, -3), 230.0, -kPi / 2)));
    check(scene, single("E.1 tilted x=" + std::to_string(int(x)), tilted(p.point, 230.0, 0.25, 0.1, 0.3)));
  }
  // Interlaced, the camera moving 1 mm along the edge between the fields.
  const ContourPoint p = wp.outline.closest(Vec2(10.0, 0.0));
  Shot s;
  s.name = "E.1 interlaced moving";
  s.cam_even = above(p.point, 230.0, -kPi / 2);
  s.cam_odd = above(p.point + Vec2(1.0, 0.3), 230.0, -kPi / 2);
  s.interlaced = true;
  check(scene, s);
  // A window off the centre, odd origin.
  Shot o = single("E.1 off-centre window", above(p.point + Vec2(-8, 5), 230.0, 0.2));
  o.centred = false;
  o.window = ImageWindow{131, 77, 96, 120};
  check(scene, o);
}

TEST(RendererEquality, ConstantCurvatureE2AndCorners) {
  along(constant_curvature_plate_e2(), "E.2", {50.0, 110.0, 140.0, 200.0, 260.0, 330.0, 420.0}, 200.0);
  along(corner_block(kPi / 2), "corner 90", {150.0, 210.0}, 200.0);
  along(corner_block(-kPi / 2), "corner -90", {150.0, 210.0}, 200.0);
  along(corner_block(2.6), "corner 149 deg", {190.0}, 150.0);
}

TEST(RendererEquality, RandomOutlineAndMarkers) {
  RandomOutlineParams rp;
  rp.seed = 3;
  Workpiece wp;
  wp.name = "random";
  wp.outline = contour_of(random_outline(rp).loop);
  wp.height = 20.0;
  const double L = wp.outline.length();
  along(wp, "random", {0.1 * L, 0.3 * L, 0.55 * L, 0.8 * L}, 180.0);
  along(ellipse_marker(40.0, 20.0, 0.3), "ellipse", {10.0, 60.0}, 200.0);
  along(circle_marker(6.0), "small circle", {1.0}, 200.0);
  along(rectangle_marker(80.0, 50.0, 0.2), "rectangle", {20.0}, 200.0);
}

TEST(RendererEquality, EdgeAlongTheRowsAndNothingInView) {
  const Workpiece wp = rectangle_marker(400.0, 400.0);
  PlanarScene scene;
  scene.add(wp, Pose::Identity());
  // The top edge y = 200 runs along the image rows: most rows have no pixel near it.
  check(scene, single("edge along the rows", above(Vec2(0.0, 200.3), 200.0, 0.0)));
  check(scene, single("edge almost along the rows", above(Vec2(0.0, 198.0), 200.0, 0.02)));
  check(scene, single("inside, no edge", above(Vec2(0.0, 0.0), 200.0, 0.0)));
  check(scene, single("outside, no edge", above(Vec2(0.0, 260.0), 200.0, 0.0)));
  Shot s;
  s.name = "edge along the rows, interlaced";
  s.cam_even = above(Vec2(0.0, 200.3), 200.0, 0.0);
  s.cam_odd = above(Vec2(0.0, 200.9), 200.0, 0.0);
  s.interlaced = true;
  check(scene, s);
}

TEST(RendererEquality, WallsToolAndDoorUseTheReferencePath) {
  Workpiece wp = sine_plate_e1();
  const ContourPoint p = wp.outline.closest(Vec2(0.0, 0.0));
  PlanarScene walls(200.0, true);
  walls.add(wp, Pose::Identity());
  Shot s = single("E.1 with walls", above(p.point + Vec2(0, -8), 230.0, 0.0));
  s.expect_fast = false;
  check(walls, s);
  PlanarScene scene;
  scene.add(wp, Pose::Identity());
  ToolDisc tool;
  tool.T_abs_tool = make_pose(Mat3::Identity(), Vec3(p.point.x(), p.point.y() - 12.5, 20.0));
  Shot t = single("E.1 with the tool disc", above(p.point, 230.0, 0.0));
  t.tool = &tool;
  t.expect_fast = false;
  check(scene, t);
  const DoorSurface door = DoorSurface::car_door(1000.0);
  DoorScene ds(door, Pose::Identity());
  Shot d = single("door", make_pose(rot_z(kPi), Vec3(0.0, 0.0, 200.0)));
  d.expect_fast = false;
  check(ds, d);
}

}  // namespace
}  // namespace visforce::emu
