// The vision partition: the pose history at an image's exposure, the generic contour mode on
// rendered images of a straight edge whose pose is known (the emulator's renderer, exact-area
// anti-aliasing), the logged path entry (6.10)-(6.14), publication stamped with the exposure,
// skill dispatch and no allocation per step.

#include <cmath>

#include <gtest/gtest.h>

#include "core/units.hpp"
#include "no_allocation.hpp"
#include "partition_rig.hpp"
#include "partitions/contour_features.hpp"
#include "partitions/pose_history.hpp"
#include "plant/workpieces.hpp"
#include "sensors/camera_renderer.hpp"

namespace visforce::test {
namespace {

using partitions::PoseSample;
using partitions::VisionMode;
using partitions::VisionStatus;

PoseSample sample_at(TimeUs t, const JointVec& q) {
  PoseSample s;
  s.t_us = t;
  s.q = q;
  s.phase = partitions::ControlPhase::running;
  return s;
}

TEST(PoseHistory, InterpolatesAtTheExposureTime) {
  partitions::PoseHistory h;
  const robot::Kuka361 robot;
  JointVec q0 = working_joints(), dq;
  dq << 0.01, -0.02, 0.015, 0.03, -0.01, 0.02;
  for (int k = 0; k < 10; ++k) {
    PoseSample s = sample_at(10'000 * k, q0 + k * dq);
    s.W_tf = Wrench::Constant(k);
    s.subtask = static_cast<std::uint8_t>(k);
    h.push(s);
  }
  PoseSample out;
  ASSERT_TRUE(h.at_time(43'000, robot, out));
  const JointVec q_expected = q0 + 4.3 * dq;
  EXPECT_LT((out.q - q_expected).norm(), 1e-12);
  EXPECT_LT((out.T_abs_ee.matrix() - robot.fk(q_expected).matrix()).norm(), 1e-9);
  EXPECT_NEAR(out.W_tf(2), 4.3, 1e-12);
  EXPECT_EQ(out.subtask, 4);  // the nearer sample's discrete fields
  EXPECT_TRUE(h.at_time(90'000 + 20'000, robot, out));   // hold the newest for up to 20 ms
  EXPECT_FALSE(h.at_time(90'000 + 20'001, robot, out));
  EXPECT_FALSE(h.at_time(-1, robot, out));                // before the oldest
  // A full history forgets the oldest samples.
  for (int k = 10; k < 10 + partitions::kPoseHistory; ++k) h.push(sample_at(10'000 * k, q0));
  EXPECT_EQ(h.size(), partitions::kPoseHistory);
  EXPECT_FALSE(h.at_time(50'000, robot, out));
  // Out-of-order samples are ignored.
  h.push(sample_at(0, q0));
  EXPECT_EQ(h.newest().t_us, 10'000 * (9 + partitions::kPoseHistory));
}

// A rig whose camera looks straight down from 200 mm onto a dark rectangle whose right edge
// passes `edge_x` mm right of the optical axis, turned by `edge_angle` (rad, counter-clockwise).
struct ContourRig {
  explicit ContourRig(const std::string& program, partitions::SkillRegistry reg = {}) : rig(program, reg) {
    robot::Kuka361 robot;
    const Pose T_abs_ee = robot.fk(working_joints());
    T_abs_cam = make_pose(Mat3::Identity(), Vec3(800.0, 50.0, 400.0));  // z up: looking down
    rig.config.camera.T_ee_cam = T_abs_ee.inverse() * T_abs_cam;
    rig.config.camera.contour_depth_mm = -200.0;
    rig.config.camera.intrinsics = vision::CameraIntrinsics{6.15, 0.011, 255.5, 255.5};
    rig.config.camera.window_u0 = 192;
    rig.config.camera.window_v0 = 192;
    rig.config.frame_origin[0] = partitions::TaskFrameOrigin::camera;
    q = working_joints();
  }

  // Renders the edge into the grabber and completes the frame, exposed at t.
  void grab(TimeUs t, double edge_x, double edge_angle) {
    marker = emu::rectangle_marker(100.0, 300.0, edge_angle);
    // The marker's right edge through (800 + edge_x, 50) at table height 200.
    const Vec2 right_mid = Eigen::Rotation2Dd(edge_angle).toRotationMatrix() * Vec2(50.0, 0.0);
    const Pose T_abs_wp = make_pose(Mat3::Identity(), Vec3(800.0 + edge_x - right_mid.x(), 50.0 - right_mid.y(), 200.0));
    emu::PlanarScene scene;
    scene.add(marker, T_abs_wp);
    emu::CameraIntrinsics ci;
    emu::RenderSettings rs;
    rs.noise_sigma = 0.0;
    emu::CameraRenderer renderer(ci, rs);
    const emu::ImageWindow w = emu::ImageWindow::centred(ci, 128, 128);
    renderer.render(scene, T_abs_cam, w, rig.frames.grab_target(), 128);
    ASSERT_TRUE(rig.frames.complete_grab(t, 128, 128, 128));
  }

  // Control states around t: the robot at rest, subtask 0 running, tf = camera frame.
  void poses_around(TimeUs t) {
    for (TimeUs s = t - 50'000; s <= t + 10'000; s += 10'000) {
      PoseSample p = sample_at(s, q);
      p.T_ee_tf = rig.config.camera.T_ee_cam;
      ASSERT_TRUE(rig.channels.poses.push(p, s));
    }
  }

  PartitionRig rig;
  Pose T_abs_cam;
  JointVec q;
  emu::Workpiece marker = emu::rectangle_marker();
};

constexpr char kAlignProgram[] =
    "TASK a { task frame: fixed x: feature distance in camera frame 0 mm θz: feature angle in camera frame 0 rad "
    "until time > 100 s }";

TEST(VisionPartition, ContourModeMeasuresAStraightEdge) {
  for (const double angle : {0.0, 0.2, -0.15}) {
    ContourRig c(kAlignProgram);
    ASSERT_TRUE(c.rig.parsed) << c.rig.parse_message;
    c.poses_around(1'000'000);
    c.grab(1'000'000, 10.0, angle);
    c.rig.vision->step(1'080'000);
    const partitions::VisionResult& r = c.rig.vision->last_result();
    ASSERT_EQ(r.mode, VisionMode::contour);
    ASSERT_EQ(r.status, VisionStatus::ok) << partitions::to_string(r.status);
    ASSERT_TRUE(r.contour.valid);
    // The edge crosses the camera's y = 0 line at x = 10 / cos(angle) ... along the edge the
    // line is x = 10 − y·tan(angle) through (10, 0) since it was placed through (10, 0).
    EXPECT_NEAR(r.contour.x_cam, 10.0, 0.05) << angle;
    EXPECT_NEAR(r.contour.theta, angle, 2e-3) << angle;
    // Features (tf = camera frame): distance from the optical axis to the line along x, and the
    // angle: f^m = −d, f^m = −θ.
    const double d = 10.0 * std::cos(angle);
    EXPECT_NEAR(r.feature[0], -d * std::cos(angle), 0.05);
    EXPECT_TRUE(r.feature_valid[0]);
    EXPECT_NEAR(r.feature[5], -angle, 2e-3);
    EXPECT_TRUE(r.feature_valid[5]);
    EXPECT_FALSE(r.feature_valid[2]);  // along the optical axis: no distance feature
    // Published, stamped with the exposure.
    const rt::ReadInfo info = c.rig.channels.vision.fetch(1'080'000, 200'000);
    EXPECT_EQ(info.status, rt::ReadStatus::new_data);
    EXPECT_EQ(info.stamp, 1'000'000);
    EXPECT_EQ(info.age, 80'000);
  }
}

TEST(VisionPartition, LogsTheOffsetContourInAbsoluteCoordinates) {
  ContourRig c(kAlignProgram);
  c.rig.config.tool.radius_mm = 12.5;
  c.rig.config.vision.object_side = partitions::ObjectSide::left;
  c.poses_around(1'000'000);
  c.grab(1'000'000, 10.0, 0.0);
  c.rig.vision->step(1'080'000);
  const partitions::VisionResult& r = c.rig.vision->last_result();
  ASSERT_TRUE(r.path.valid);
  // The edge at abs x = 810; the tool path lies r_t beyond it, away from the object: x = 822.5,
  // on the camera's y = 0 line: abs y = 50. No contact force: no (6.14) shift.
  EXPECT_NEAR(r.path.x, 822.5, 0.05);
  EXPECT_NEAR(r.path.y, 50.0, 1e-6);
  EXPECT_EQ(r.path.index, 0u);
}

TEST(VisionPartition, CameraSetupCorrectionFollowsTheContactForce) {
  ContourRig c(kAlignProgram);
  c.rig.config.camera.stiffness_n_mm = 20.0;
  // A contact force of 30 N on the robot along abs +x (expressed in the tf = camera frame).
  for (TimeUs s = 950'000; s <= 1'010'000; s += 10'000) {
    PoseSample p = sample_at(s, c.q);
    p.T_ee_tf = c.rig.config.camera.T_ee_cam;
    p.W_tf.head<3>() = c.T_abs_cam.linear().transpose() * Vec3(30.0, 0.0, 0.0);
    ASSERT_TRUE(c.rig.channels.poses.push(p, s));
  }
  c.grab(1'000'000, 10.0, 0.0);
  c.rig.vision->step(1'080'000);
  const partitions::VisionResult& r = c.rig.vision->last_result();
  ASSERT_TRUE(r.path.valid);
  EXPECT_NEAR(r.path.x, 822.5 + 30.0 / 20.0, 0.05);  // (6.14): F / ^cam k along the force
}

TEST(VisionPartition, NoFrameNoPublication) {
  ContourRig c(kAlignProgram);
  c.poses_around(1'000'000);
  c.rig.vision->step(1'000'000);
  EXPECT_EQ(c.rig.vision->published(), 0u);
  EXPECT_EQ(c.rig.vision->idle_steps(), 1u);
  EXPECT_EQ(c.rig.channels.vision.fetch(1'000'000, 1'000'000).status, rt::ReadStatus::no_data);
}

TEST(VisionPartition, NoPoseAtTheExposure) {
  ContourRig c(kAlignProgram);
  c.poses_around(1'000'000);
  c.grab(500'000, 10.0, 0.0);  // exposed long before the oldest control state
  c.rig.vision->step(1'080'000);
  EXPECT_EQ(c.rig.vision->last_result().status, VisionStatus::no_pose);
  EXPECT_FALSE(c.rig.vision->last_result().path.valid);
}

TEST(VisionPartition, IdleWithoutVisionDirections) {
  ContourRig c("TASK m { task frame: fixed x: velocity 5 mm/s until time > 100 s }");
  c.poses_around(1'000'000);
  c.grab(1'000'000, 10.0, 0.0);
  c.rig.vision->step(1'080'000);
  EXPECT_EQ(c.rig.vision->last_result().mode, VisionMode::none);
  EXPECT_EQ(c.rig.vision->published(), 0u);
  // ... unless the configuration asks to scan the contour anyway.
  ContourRig d("TASK m { task frame: fixed x: velocity 5 mm/s until time > 100 s }");
  d.rig.config.vision.always_scan_contour = true;
  d.poses_around(1'000'000);
  d.grab(1'000'000, 10.0, 0.0);
  d.rig.vision->step(1'080'000);
  EXPECT_EQ(d.rig.vision->last_result().mode, VisionMode::contour);
  EXPECT_TRUE(d.rig.vision->last_result().path.valid);
}

int g_vision_calls = 0;
bool fake_vision(void*, const partitions::VisionContext& ctx, partitions::VisionResult& r) {
  ++g_vision_calls;
  EXPECT_TRUE(ctx.pose_valid);
  EXPECT_EQ(ctx.image.width(), 128);
  EXPECT_EQ(r.mode, VisionMode::skill);
  r.feature[1] = 42.0;
  r.feature_valid[1] = true;
  return true;
}

TEST(VisionPartition, DispatchesToTheSkillsVisionHook) {
  partitions::SkillHooks hooks;
  hooks.name = "edge_following";
  hooks.vision_process = fake_vision;
  partitions::SkillRegistry reg;
  reg.set(partitions::SkillId::edge_following, &hooks);
  ContourRig c("TASK e { task frame: fixed skill: edge_following y: feature distance in camera frame 0 mm until time > 100 s }", reg);
  ASSERT_TRUE(c.rig.parsed) << c.rig.parse_message;
  for (TimeUs s = 950'000; s <= 1'010'000; s += 10'000) {
    PoseSample p = sample_at(s, c.q);
    p.skill = partitions::SkillId::edge_following;
    ASSERT_TRUE(c.rig.channels.poses.push(p, s));
  }
  g_vision_calls = 0;
  c.grab(1'000'000, 10.0, 0.0);
  c.rig.vision->step(1'080'000);
  EXPECT_EQ(g_vision_calls, 1);
  EXPECT_EQ(c.rig.vision->last_result().mode, VisionMode::skill);
  EXPECT_EQ(c.rig.vision->last_result().feature[1], 42.0);
}

TEST(VisionPartition, StepDoesNotAllocate) {
  ContourRig c(kAlignProgram);
  c.poses_around(1'000'000);
  c.grab(1'000'000, 10.0, 0.1);
  EXPECT_NO_ALLOCATION(c.rig.vision->step(1'080'000));
  EXPECT_EQ(c.rig.vision->last_result().status, VisionStatus::ok);
}

TEST(VisionTiming, ContourModeStagesAreMeasuredWithTheStageClock) {
  ContourRig c(kAlignProgram);
  for (int i = 0; i < 8; ++i) c.rig.stage_clock.vision_us[i] = 100 * (i + 1);
  c.poses_around(1'000'000);
  c.grab(1'000'000, 10.0, 0.0);
  c.rig.clock.set(1'080'000);
  c.rig.vision->step(1'080'000);
  ASSERT_EQ(c.rig.vision->last_result().status, VisionStatus::ok);
  const rt::VisionMonitor& m = c.rig.vision->monitor();
  using rt::VisionStage;
  EXPECT_EQ(m.stage(VisionStage::grab).last_us(), 100u);
  EXPECT_EQ(m.stage(VisionStage::isef_scan).last_us(), 200u);
  EXPECT_EQ(m.stage(VisionStage::fits).last_us(), 400u);
  EXPECT_EQ(m.stage(VisionStage::geometry).last_us(), 500u);
  EXPECT_EQ(m.stage(VisionStage::logging).last_us(), 800u);
  // Stages the contour mode does not run are not recorded.
  EXPECT_EQ(m.stage(VisionStage::relative_area).count(), 0u);
  EXPECT_EQ(m.stage(VisionStage::matching).count(), 0u);
  EXPECT_EQ(m.stage(VisionStage::feedforward).count(), 0u);
  EXPECT_EQ(m.cycle().last_us(), 100u + 200u + 400u + 500u + 800u);
  EXPECT_EQ(m.cycles(), 1u);
}

TEST(VisionTiming, ReducesProcessingWhileTheControlPartitionIsDegraded) {
  ContourRig c(kAlignProgram);
  for (TimeUs s = 950'000; s <= 1'050'000; s += 10'000) {
    PoseSample p = sample_at(s, c.q);
    p.T_ee_tf = c.rig.config.camera.T_ee_cam;
    p.degraded = true;
    ASSERT_TRUE(c.rig.channels.poses.push(p, s));
  }
  c.grab(1'000'000, 10.0, 0.0);
  c.rig.vision->step(1'080'000);
  c.grab(1'040'000, 10.0, 0.0);
  c.rig.vision->step(1'120'000);
  // One processed, one released unprocessed; no log record while reduced (optional stage).
  EXPECT_EQ(c.rig.vision->published(), 1u);
  EXPECT_EQ(c.rig.vision->frames_skipped(), 1u);
  EXPECT_EQ(c.rig.channels.vision_log.size(), 0u);
  EXPECT_EQ(c.rig.vision->monitor().stage(rt::VisionStage::logging).count(), 0u);
}

// Eight vision cycles 40 ms apart, each with a fresh frame, with `stage` taking 15 ms (over
// the 10 ms cycle budget).
void run_slow_stage(ContourRig& c, rt::VisionStage stage, TimeUs& t) {
  c.rig.stage_clock.vision_us[static_cast<int>(stage)] = 15'000;
  for (int k = 0; k < 8; ++k, t += 40'000) {
    c.poses_around(t);
    c.grab(t, 10.0, 0.0);
    c.rig.clock.set(t + 80'000);
    c.rig.vision->step(t + 80'000);
  }
}

int level_changes(ContourRig& c) {
  rt::SpscRing<partitions::PartitionEvent, partitions::kEventLogCapacity>::Message m;
  int changes = 0;
  while (c.rig.channels.vision_events.pop(m)) changes += m.value.kind == partitions::EventKind::level_change;
  return changes;
}

TEST(VisionTiming, ASlowProcessingStageDegradesAndShedsEverySecondFrame) {
  ContourRig c(kAlignProgram);
  TimeUs t = 1'000'000;
  run_slow_stage(c, rt::VisionStage::isef_scan, t);
  // Overruns in cycles 1 and 2 degrade; from then on every second frame is released
  // unprocessed (an on-time cycle), so the run of overruns never reaches five.
  EXPECT_EQ(c.rig.vision->degradation().level(), rt::DegradationLevel::degraded);
  EXPECT_EQ(c.rig.vision->frames_skipped(), 3u);
  EXPECT_EQ(c.rig.vision->published(), 5u);
  EXPECT_EQ(c.rig.vision->monitor().cycle().overruns(), 5u);
  EXPECT_EQ(c.rig.vision->monitor().stage(rt::VisionStage::isef_scan).overruns(), 5u);
  EXPECT_EQ(level_changes(c), 1);
}

TEST(VisionTiming, FiveOverrunsInARowStopPublishing) {
  ContourRig c(kAlignProgram);
  TimeUs t = 1'000'000;
  run_slow_stage(c, rt::VisionStage::grab, t);  // every cycle, processed or not, overruns
  EXPECT_EQ(c.rig.vision->degradation().level(), rt::DegradationLevel::safe_stop);
  EXPECT_EQ(level_changes(c), 2);  // nominal -> degraded -> safe_stop
  const std::uint32_t published = c.rig.vision->published();
  c.poses_around(t);
  c.grab(t, 10.0, 0.0);
  c.rig.vision->step(t + 80'000);
  EXPECT_EQ(c.rig.vision->published(), published);  // safe stop: nothing more
}

TEST(ContourFeatures, FeaturesNeedAFittingAxis) {
  tff::Program p;
  tff::ParseError err;
  const char text[] =
      "TASK a { task frame: fixed y: feature distance 0 mm θx: feature angle 0 rad until θz feature angle > 1 rad }";
  ASSERT_TRUE(tff::parse_program(text, sizeof text - 1, p, err)) << err.message;
  EXPECT_TRUE(partitions::uses_vision_features(p.subtasks[0]));
  partitions::ContourMeasurement m;
  m.valid = true;
  m.x_cam = 4.0;
  m.theta = 0.0;
  m.z_cam = -200.0;
  partitions::VisionResult r;
  // tf = camera turned half a turn about x (z down): the task frame origin 30 mm right of the
  // optical axis (in camera x).
  const Mat3 R_tf_cam = rot_x(kPi).transpose();
  partitions::contour_features(p.subtasks[0], m, R_tf_cam, Vec3(30.0, 0.0, -200.0), r);
  // y of the tf is −y of the camera: the contour is at camera x = 4, the tf origin at x = 30;
  // the distance vector (−26, 0) has no y component.
  EXPECT_TRUE(r.feature_valid[1]);
  EXPECT_NEAR(r.feature[1], 0.0, 1e-12);
  EXPECT_FALSE(r.feature_valid[3]);  // θx is not along the optical axis
  EXPECT_TRUE(r.feature_valid[5]);   // read by the until-condition
  EXPECT_NEAR(r.feature[5], 0.0, 1e-12);
}

}  // namespace
}  // namespace visforce::test
