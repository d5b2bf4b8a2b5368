// Corners (chapter 7): the planner of Fig. 7.5 on a kinematic tool, and the corner detection and
// refinement of §7.2 on rendered images of a 90° convex corner.
#include <gtest/gtest.h>

#include <cmath>

#include "core/units.hpp"
#include "no_allocation.hpp"
#include "scene_render.hpp"
#include "skills/corner.hpp"

namespace visforce::skills {
namespace {

// The tool centre runs along y = -12.5 towards a 90° left corner at the origin: the offset
// corner of (7.1) is (0, -12.5) and the tool must round the vertex on a 12.5 mm arc.
TEST(CornerPlanner, SlowsDownTurnsAtConstantSpeedAndSpeedsUp) {
  CornerPlanner p;
  p.config.v_normal = 50.0;
  p.config.v_corner = 10.0;
  CornerEvent ev;
  ev.kind = CornerEventKind::detected;
  ev.offset_corner = Vec2(0.0, -12.5);
  ev.turn = kPi / 2;
  path::PlanarPose tool{-40.0, -12.5, 0.0};
  const double dt = 0.01;
  bool saw[5] = {};
  double v_at_corner = -1.0;
  double turned_total = 0.0;
  int passed = 0;
  double max_v_in_corner = 0.0;
  for (int k = 0; k < 2000; ++k) {
    CornerPlannerInput in;
    in.dt_s = dt;
    in.tool = tool;
    in.F_y = 30.0;
    in.event = k == 0 ? ev : CornerEvent{};
    CornerPlannerOutput out{};
    EXPECT_NO_ALLOCATION({ out = p.step(in); });
    saw[static_cast<int>(out.state)] = true;
    if (out.state == CornerState::corner) {
      if (v_at_corner < 0) v_at_corner = out.v_x;
      max_v_in_corner = std::max(max_v_in_corner, out.v_x);
      EXPECT_TRUE(out.override_feedforward);
      // (7.5) about the downward task z: −v/(r_t − F/k).
      EXPECT_NEAR(out.omega_ff, -out.v_x / (12.5 - 30.0 / 13.2), 1e-12);
    }
    if (out.corner_passed) ++passed;
    // Kinematic tool: moves along its heading; the task frame turns at −ω_ff about abs z
    // (task z down) — the end effector's arc of radius r_t − F/k.
    const double w_abs = out.override_feedforward ? -out.omega_ff : 0.0;
    tool.x += out.v_x * dt * std::cos(tool.theta);
    tool.y += out.v_x * dt * std::sin(tool.theta);
    tool.theta += w_abs * dt;
    turned_total += w_abs * dt;
    if (out.state == CornerState::normal && saw[static_cast<int>(CornerState::speed_up)]) break;
  }
  EXPECT_TRUE(saw[static_cast<int>(CornerState::slow_down)]);
  EXPECT_TRUE(saw[static_cast<int>(CornerState::corner)]);
  EXPECT_TRUE(saw[static_cast<int>(CornerState::speed_up)]);
  EXPECT_EQ(passed, 1);
  EXPECT_NEAR(v_at_corner, 10.0, 1e-9) << "v_corner reached at the corner";
  EXPECT_NEAR(max_v_in_corner, 10.0, 1e-9) << "constant speed round the corner";
  EXPECT_NEAR(turned_total, kPi / 2, 0.03);
  EXPECT_NEAR(tool.theta, kPi / 2, 0.03);
  EXPECT_EQ(p.state(), CornerState::normal);
}

TEST(CornerPlanner, LookAheadCapsTheSpeedWhileTheTopLinesSeeNoEdge) {
  CornerPlanner p;
  p.config.v_normal = 80.0;
  p.config.v_centre_limit = 50.0;
  CornerPlannerInput in;
  in.look_ahead_edge = false;
  CornerPlannerOutput out;
  for (int k = 0; k < 100; ++k) out = p.step(in);
  EXPECT_EQ(out.state, CornerState::look_ahead);
  EXPECT_DOUBLE_EQ(out.v_x, 50.0);
  in.look_ahead_edge = true;
  for (int k = 0; k < 200; ++k) out = p.step(in);
  EXPECT_EQ(out.state, CornerState::normal);
  EXPECT_DOUBLE_EQ(out.v_x, 80.0);
  // Below the centre-lines limit the look-ahead does not slow down.
  CornerPlanner slow;
  slow.config.v_normal = 40.0;
  in.look_ahead_edge = false;
  out = slow.step(in);
  EXPECT_EQ(out.state, CornerState::normal);
  EXPECT_DOUBLE_EQ(out.v_x, 40.0);
}

// The speed a curve ahead allows: the task frame turns at v·κ, kept within curve_turn_rate;
// without the feedforward the tracking loop alone turns it, v ≤ √(coeff/κ); never below
// v_corner. Analytic values for κ = 1/25 mm.
TEST(CornerPlanner, CurvatureAheadCapsTheSpeed) {
  CornerPlanner p;
  p.config.v_normal = 50.0;
  p.config.v_corner = 10.0;
  p.config.curve_turn_rate = 0.8;
  p.config.feedback_curve_coeff = 0.5 * 30.0 * 2.0 * 4.0 * 0.09;  // ½F_d·K^tr·K^f·k_inv = 10.8
  CornerPlannerInput in;
  in.kappa_ahead = 1.0 / 25.0;
  CornerPlannerOutput out;
  for (int k = 0; k < 200; ++k) out = p.step(in);
  EXPECT_NEAR(out.v_x, 0.8 * 25.0, 1e-9);  // 20 mm/s: 0.8 rad/s on a 25 mm tool path
  in.feedforward = false;
  for (int k = 0; k < 200; ++k) out = p.step(in);
  EXPECT_NEAR(out.v_x, std::sqrt(10.8 * 25.0), 1e-9);  // 16.4 mm/s
  in.kappa_ahead = 1.0;  // tighter than any tool path: the corner speed is the floor
  for (int k = 0; k < 200; ++k) out = p.step(in);
  EXPECT_NEAR(out.v_x, 10.0, 1e-9);
  in.kappa_ahead = 0.0;
  for (int k = 0; k < 400; ++k) out = p.step(in);
  EXPECT_NEAR(out.v_x, 50.0, 1e-9);
  p.config.adaptive_speed = false;  // the book's constant-speed runs
  in.kappa_ahead = 1.0 / 25.0;
  out = p.step(in);
  EXPECT_NEAR(out.v_x, 50.0, 1e-9);
}

// An adaptive cruise (`x: velocity V adaptive`): the plan's target at its deceleration, the
// speed-up at most cruise_speed_up, and the force governor: hold past half its bound, slow down
// past three quarters.
TEST(CornerPlanner, TheCruiseFollowsThePlanAndTheForceGovernor) {
  CornerPlanner p;
  p.config.v_normal = 150.0;
  p.config.cruise = true;
  p.config.cruise_speed_up = 100.0;
  p.config.cruise_force_bound = 10.0;
  p.set_speed(100.0);
  CornerPlannerInput in;
  in.cruise_valid = true;
  in.cruise_accel = 500.0;
  in.cruise_target = 40.0;
  CornerPlannerOutput out = p.step(in);
  EXPECT_NEAR(out.v_x, 95.0, 1e-9);  // down at 500 mm/s² for 10 ms
  for (int k = 0; k < 50; ++k) out = p.step(in);
  EXPECT_NEAR(out.v_x, 40.0, 1e-9);
  in.cruise_target = 150.0;
  out = p.step(in);
  EXPECT_NEAR(out.v_x, 41.0, 1e-9);  // up at the cruise's 100 mm/s², not the joints' 500
  in.force_error = 6.0;               // past half the bound: hold
  out = p.step(in);
  EXPECT_NEAR(out.v_x, 41.0, 1e-9);
  in.force_error = -10.0;             // at the bound: the full deceleration
  out = p.step(in);
  EXPECT_NEAR(out.v_x, 36.0, 1e-9);
  in.force_error = 0.0;
  in.cruise_valid = false;            // no preview: chapter 7's caps at v_centre_limit
  for (int k = 0; k < 100; ++k) out = p.step(in);
  EXPECT_NEAR(out.v_x, p.config.v_centre_limit, 1e-9);
}

// A corner detected while another is being taken (the camera runs r_AB ahead) is not lost: it
// is taken once the first is done.
TEST(CornerPlanner, ASecondCornerSeenDuringTheFirstIsTakenAfterIt) {
  CornerPlanner p;
  p.config.v_normal = 25.0;
  CornerEvent first;
  first.kind = CornerEventKind::detected;
  first.start = first.vertex = first.offset_corner = Vec2(0.0, 0.0);
  first.turn = kPi / 2;
  CornerEvent second = first;
  second.start = second.vertex = second.offset_corner = Vec2(12.5, 30.0);
  path::PlanarPose tool{-20.0, -12.5, 0.0};
  const double dt = 0.01;
  int corners_entered = 0;
  CornerState last = CornerState::normal;
  for (int k = 0; k < 4000; ++k) {
    CornerPlannerInput in;
    in.dt_s = dt;
    in.tool = tool;
    in.F_y = 30.0;
    in.event = k == 0 ? first : CornerEvent{};
    if (k > 0 && last == CornerState::corner && corners_entered == 1 && second.kind != CornerEventKind::none) {
      in.event = second;  // arrives in the middle of the first corner
      second.kind = CornerEventKind::none;
    }
    const CornerPlannerOutput out = p.step(in);
    if (out.state == CornerState::corner && last != CornerState::corner) ++corners_entered;
    last = out.state;
    const double w_abs = out.override_feedforward ? -out.omega_ff : 0.0;
    tool.x += out.v_x * dt * std::cos(tool.theta);
    tool.y += out.v_x * dt * std::sin(tool.theta);
    tool.theta += w_abs * dt;
  }
  EXPECT_EQ(corners_entered, 2);
  EXPECT_EQ(p.corner().vertex, Vec2(12.5, 30.0));
}

// Camera 100 mm above the plane (5.6 px/mm, §7.4), looking down, its y axis along the travel
// (+x abs), its x axis to the right (−y abs); 128×128 image.
Pose camera_at(double x, double y, double heading) {
  Mat3 R;
  const Vec3 fy(std::cos(heading), std::sin(heading), 0.0);
  const Vec3 fx(std::sin(heading), -std::cos(heading), 0.0);
  R.col(0) = fx;
  R.col(1) = fy;
  R.col(2) = Vec3(0, 0, 1);
  return make_pose(R, Vec3(x, y, 100.0));
}

TEST(CornerLines, ImageAndPlaneAreInversesAtTheCalibratedDepth) {
  // The line handed to the corner detector (plane → image) must land where the measured one
  // came from (image → plane), with the book's fixed contour depth and with a plane height,
  // under a camera-setup deflection.
  ContourVisionConfig cfg;
  cfg.camera.c_x = 63.5;
  cfg.camera.c_y = 63.5;
  cfg.k_cam = 21.2;
  ContourImageInput in;
  in.T_abs_ee = camera_at(30.0, -12.0, 0.4);
  in.F_abs = Vec2(3.0, -25.0);
  for (const double depth : {-100.0, 0.0}) {
    cfg.depth_mm = depth;
    cfg.plane_z_abs = 0.0;  // with depth 0 the contour lies in the plane z = 0, 100 mm below
    const vision::PlanarLine img{7.5, -3.0, 0.3};
    const auto plane = image_line_to_plane(img, in, cfg);
    ASSERT_TRUE(plane.ok());
    const auto back = plane_line_to_image(plane.value(), in, cfg);
    ASSERT_TRUE(back.ok());
    // The same line: the point lies on it and the angles agree.
    const double off = (back->x - img.x) * std::cos(img.theta) + (back->y - img.y) * std::sin(img.theta);
    EXPECT_NEAR(off, 0.0, 1e-9) << depth;
    EXPECT_NEAR(vision::wrap_angle(back->theta - img.theta), 0.0, 1e-12) << depth;
  }
}

TEST(CornerVision, DetectsAndRefinesA90DegreeCorner) {
  // Object: the quadrant x < 0, y > 0 (to the left of travel along +x), corner at the origin.
  const test::WorldSdf sdf = test::world_polygon({{-300, 0}, {0, 0}, {0, 300}, {-300, 300}});
  CornerVision cv;
  cv.contour.camera.c_x = 63.5;
  cv.contour.camera.c_y = 63.5;
  cv.contour.scan.principal = {63.5, 63.5};
  cv.contour.r_t = 12.5;
  cv.contour.k_cam = 21.2;
  ContourImageInput in;
  in.T_ee_cam = Pose::Identity();
  // The task frame: x along the travel, y away from the object, z down (docs/skills.md).
  in.T_ee_tf = make_pose(rot_x(kPi), Vec3::Zero());
  bool detected = false;
  CornerEvent ev{};
  int logged = 0;
  for (double x = -40.0; x < 8.0 && !detected; x += 0.5) {
    in.T_abs_ee = camera_at(x, 0.0, 0.0);
    const auto img = test::render_scene(in.T_abs_ee, cv.contour.camera, 128, 128, sdf);
    const CornerVisionResult r = cv.step(img.view(), in, false, false);
    if (r.contour.logged) ++logged;
    if (r.event.kind == CornerEventKind::detected) {
      detected = true;
      ev = r.event;
      EXPECT_LT(x, 2.0) << "detected before the camera passed the corner";
    }
  }
  ASSERT_TRUE(detected);
  EXPECT_GT(logged, 50);
  // Logged entries are the offset contour y = -12.5 (the tool path before the corner).
  EXPECT_NEAR(cv.pipeline().log().newest().y, -12.5, 0.3);
  EXPECT_NEAR(ev.offset_corner.x(), 0.0, 1.0);
  EXPECT_NEAR(ev.offset_corner.y(), -12.5, 0.3);
  EXPECT_NEAR(ev.start.norm(), 0.0, 1.0);  // convex: the arc about the vertex starts abeam it
  EXPECT_NEAR(ev.turn, kPi / 2, 0.1);
  EXPECT_TRUE(cv.corner_pending());
  // The end effector turns; once the camera is back over the edge after the corner (x = 0,
  // looking along +y) the corner is refined from a centred measurement.
  in.T_abs_ee = camera_at(0.0, 15.0, kPi / 2);
  const auto img = test::render_scene(in.T_abs_ee, cv.contour.camera, 128, 128, sdf);
  const CornerVisionResult r = cv.step(img.view(), in, false, false);
  ASSERT_EQ(r.event.kind, CornerEventKind::refined);
  EXPECT_NEAR(r.event.offset_corner.x(), 0.0, 0.2);
  EXPECT_NEAR(r.event.offset_corner.y(), -12.5, 0.2);
  EXPECT_NEAR(r.event.start.norm(), 0.0, 0.3);
  EXPECT_NEAR(r.event.turn, kPi / 2, 0.02);
  EXPECT_NEAR(r.event.vertex.norm(), 0.0, 0.3);
  // The log restarted with the edge after the corner: the offset line x = 12.5.
  EXPECT_EQ(cv.pipeline().log().size(), 1);
  EXPECT_NEAR(cv.pipeline().log().newest().x, 12.5, 0.3);
}

}  // namespace
}  // namespace visforce::skills
