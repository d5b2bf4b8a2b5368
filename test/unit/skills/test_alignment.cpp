// 3D alignment (chapter 5) closed on rendered images: a camera starting 20 mm off the
// rectangle's centre, turned 10° about its axis and tilted 10°, runs the four steps of
// Fig. 5.5 at 12.5 Hz (§5.3.1) and must end centred, parallel and at the set distance.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "core/units.hpp"
#include "no_allocation.hpp"
#include "scene_render.hpp"
#include "skills/alignment.hpp"

namespace visforce::skills {
namespace {

Mat3 axis_angle(const Vec3& w) {
  const double a = w.norm();
  if (a < 1e-15) return Mat3::Identity();
  return Eigen::AngleAxisd(a, w / a).toRotationMatrix();
}

struct AlignRun {
  bool done = false;
  int images = 0;
  int step_reached[6] = {};
  double centre_px = 1e9;       // true image position of the object's centre
  double tilt_deg = 1e9;        // angle between the optical axis and the plane normal
  double depth_error_mm = 1e9;
  double yaw_deg = 1e9;         // long side vs image x
};

AlignRun align(AlignmentObject object, double dx, double dy, double yaw, double tilt_x, double tilt_y, int max_images) {
  Alignment al;
  al.config.object = object;
  al.config.camera.c_x = 127.5;
  al.config.camera.c_y = 127.5;
  al.config.z_d = -300.0;
  test::WorldSdf sdf;
  if (object == AlignmentObject::rectangle) {
    al.config.x_w = 80.0;
    sdf = test::world_polygon({{-40, -25}, {40, -25}, {40, 25}, {-40, 25}});
  } else {
    const double a = 30.0, b = object == AlignmentObject::circle ? 30.0 : 20.0;
    al.config.x_w = 2.0 * a;
    // sqrt rather than std::hypot: the same value here, and several times cheaper.
    sdf = [a, b](double x, double y) { return (std::sqrt((x * x) / (a * a) + (y * y) / (b * b)) - 1.0) * b; };
  }
  // Camera looking down (camera z up) from 330 mm at a point (dx, dy) off the centre, turned by
  // `yaw` about its axis, then tilted about its x and y axes through the looked-at point.
  const Vec3 target(dx, dy, 0.0);
  const Mat3 R0 = rot_z(yaw);
  const Mat3 R = R0 * rot_x(tilt_x) * rot_y(tilt_y);
  Pose T_abs_cam = make_pose(R, target + R * Vec3(0.0, 0.0, 330.0));
  const double dt = 0.08;
  AlignRun r;
  // The rectangle's relative-area angles are sensitive to the anti-aliasing (their quantisation
  // is about a degree, docs/skills.md): full 16×16 supersampling there; 8×8 for circle and
  // ellipse, whose extents are whole pixels anyway (4× less rendering).
  vision::test::RenderOptions look;
  look.supersample = object == AlignmentObject::rectangle ? 16 : 8;
  for (int k = 0; k < max_images; ++k) {
    const auto img = test::render_scene(T_abs_cam, al.config.camera, 256, 256, sdf, 0.0, look);
    AlignmentOutput out;
    EXPECT_NO_ALLOCATION({ out = al.step(img.view()); });
    ++r.step_reached[static_cast<int>(out.step)];
    if (std::getenv("ALIGN_TRACE") && k % 10 == 0)
      std::printf("k %d step %s ex %.2f ey %.2f phi %.4f da %.4f db %.4f w %.1f h %.1f z %.1f V %.2f %.2f %.2f %.4f %.4f %.4f\n",
                  k, to_string(out.step), out.m.e_x_px, out.m.e_y_px, out.m.phi, out.m.delta_alpha, out.m.delta_beta,
                  out.m.w_p, out.m.h_p, out.m.z_m, out.V_cam(0), out.V_cam(1), out.V_cam(2), out.V_cam(3), out.V_cam(4),
                  out.V_cam(5));
    ++r.images;
    if (out.done) {
      r.done = true;
      break;
    }
    // The robot moves the camera by the commanded twist (camera axes, camera origin).
    const Mat3 Rc = T_abs_cam.linear();
    const Vec3 p = T_abs_cam.translation() + Rc * out.V_cam.head<3>() * dt;
    T_abs_cam = make_pose(Rc * axis_angle(out.V_cam.tail<3>() * dt), p);
  }
  // Truth.
  const Pose T_cam_abs = T_abs_cam.inverse();
  const Vec3 c = T_cam_abs * Vec3(0, 0, 0);
  const auto pc = vision::project(al.config.camera, c);
  if (pc.ok()) r.centre_px = std::hypot(pc->x_p, pc->y_p);
  r.tilt_deg = std::acos(std::min(1.0, T_abs_cam.linear()(2, 2))) / kDeg;
  r.depth_error_mm = std::abs(c.z() - al.config.z_d);
  const Vec3 xa = T_cam_abs.linear() * Vec3(1, 0, 0);  // the long side's direction in the camera
  r.yaw_deg = std::atan2(xa.y(), xa.x()) / kDeg;
  return r;
}

TEST(Alignment, RectangleConvergesInAllFourSteps) {
  const AlignRun r = align(AlignmentObject::rectangle, 20.0, 14.0, 10.0 * kDeg, 10.0 * kDeg, 4.0 * kDeg, 3000);
  EXPECT_TRUE(r.done) << "after " << r.images << " images";
  for (int s = 1; s <= 5; ++s) EXPECT_GT(r.step_reached[s], 0) << "step " << s;
  EXPECT_LT(r.centre_px, 1.0);
  EXPECT_LT(r.tilt_deg, 0.5);
  EXPECT_LT(r.depth_error_mm, 2.0);
  EXPECT_LT(std::abs(r.yaw_deg), 1.0);
  std::printf("rectangle: %d images (%.1f s), centre %.2f px, tilt %.3f deg, depth error %.2f mm, yaw %.3f deg\n",
              r.images, r.images * 0.08, r.centre_px, r.tilt_deg, r.depth_error_mm, r.yaw_deg);
}

TEST(Alignment, LawSignsOnFeatures) {
  // Without images: a centred, parallel view at the wrong depth moves along z only, with (5.3)
  // and (5.4): w_p = 149 px of an 80 mm wide rectangle gives z^m = −x_w·f/(w_p·μ_p).
  Alignment al;
  vision::SignedAreas a;
  a.object_pixels = 100;
  for (int i = 0; i < 4; ++i) al.step(a, 149.0, 93.0, true, 0.0, 0.0);  // steps 1-3 end at once
  const AlignmentOutput out = al.step(a, 149.0, 93.0, true, 0.0, 0.0);
  EXPECT_EQ(out.step, AlignmentStep::distance);
  const double z_m = -80.0 * 6.146 / (149.0 * 0.011);
  EXPECT_NEAR(out.m.z_m, z_m, 1e-9);
  EXPECT_NEAR(out.V_cam(2), -1.0 * (-300.0 - z_m), 1e-9);
  // Orbit feedforward of Fig. 5.2: a rotation about x with the object at depth z^m on the
  // optical axis needs v_y = ω_x·z^m to keep it still: ω × (0,0,z) + v = 0.
  Alignment tilt;
  for (int i = 0; i < 3; ++i) tilt.step(a, 149.0, 93.0, true, 0.0, 0.0);
  const AlignmentOutput o2 = tilt.step(a, 149.0, 93.0, true, 0.02, 0.0);
  ASSERT_GE(static_cast<int>(o2.step), 3);
  const Vec3 w = o2.V_cam.tail<3>();
  const Vec3 obj(0, 0, o2.m.z_m);
  EXPECT_LT((o2.V_ff.head<3>() + w.cross(obj)).norm(), 1e-9);
  EXPECT_NE(w.x(), 0.0);
}

}  // namespace
}  // namespace visforce::skills

namespace visforce::skills {
namespace {

// §5.1.1/§5.1.2: circle and ellipse. Centring (and for the ellipse the rotation about z) work;
// the tilt has no signed feature and is searched by hill climbing on whole-pixel extents,
// which the book found ill-conditioned near the goal. The test records what happens and
// checks only what the book says works. (Seen here: the circle's search drifts the tilt from
// 6° to about 7.5° in 80 s without settling; the ellipse's brings it to about 2°; neither
// meets the end condition Δh_p ≤ 1 px — as in §5.3.3/§5.3.4.)
TEST(Alignment, CircleAndEllipseShowTheBooksDifficulties) {
  for (AlignmentObject o : {AlignmentObject::circle, AlignmentObject::ellipse}) {
    const double tilt0 = 6.0;
    const AlignRun r = align(o, 20.0, 0.0, o == AlignmentObject::ellipse ? 10.0 * kDeg : 0.0, tilt0 * kDeg, 0.0, 1000);
    std::printf("%s: done %d after %d images, centre %.2f px, tilt %.2f deg (from %.1f), depth error %.1f mm, yaw %.2f deg\n",
                o == AlignmentObject::circle ? "circle" : "ellipse", r.done, r.images, r.centre_px, r.tilt_deg, tilt0,
                r.depth_error_mm, r.yaw_deg);
    EXPECT_GT(r.step_reached[3], 0) << "centring (and the ellipse's rotation) end";
    EXPECT_LT(r.centre_px, 3.0);
    EXPECT_FALSE(r.done);
  }
}

}  // namespace
}  // namespace visforce::skills
