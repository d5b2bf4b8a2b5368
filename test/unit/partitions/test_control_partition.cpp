// The control partition driven through HAL test doubles: start-up and tare, the generic
// execution of subtasks (velocity, force, vision features, fixed and variable relations), stale
// vision, skills through a test registry, the safety stops, and no allocation per step.

#include <cmath>

#include <gtest/gtest.h>

#include "core/units.hpp"
#include "force/force_pipeline.hpp"
#include "no_allocation.hpp"
#include "partition_rig.hpp"

namespace visforce::test {
namespace {

using partitions::ControlPhase;
using partitions::SkillId;
using partitions::StopReason;

// The end-effector twist of a joint velocity by finite differences of the forward kinematics
// (independent of the firmware's analytic Jacobian): [v_ee; ω] on ee axes.
Twist ee_twist_by_differences(const robot::Kuka361& robot, const JointVec& q, const JointVec& qd) {
  const double h = 1e-6;
  const Pose a = robot.fk(q - 0.5 * h * qd);
  const Pose b = robot.fk(q + 0.5 * h * qd);
  const Pose d = a.inverse() * b;  // motion of ee expressed in ee
  Twist V;
  V.head<3>() = d.translation() / h;
  const Eigen::AngleAxisd aa(d.linear());
  V.tail<3>() = aa.axis() * aa.angle() / h;
  return V;
}

TEST(ControlPartition, StartsTaresAndRemovesToolWeightAndOffset) {
  PartitionRig rig("TASK hold { task frame: fixed until time > 100 s }");
  ASSERT_TRUE(rig.parsed) << rig.parse_message;
  // A tool of 2 kg whose centre of mass is 150 mm down the sensor axis, plus a sensor offset.
  rig.config.force.calibration.tool.mass_kg = 2.0;
  rig.config.force.calibration.tool.com_fs = Vec3(0.0, 0.0, 150.0);
  const robot::Kuka361 robot;
  const Mat3 R_abs_fs = robot.fk(rig.encoders.q).linear();
  const Vec3 F_abs(0.0, 0.0, -2.0 * force::kStandardGravity);
  Wrench W;
  W.head<3>() = R_abs_fs.transpose() * F_abs;
  W.tail<3>() = Vec3(0.0, 0.0, 150.0).cross(Vec3(W.head<3>()));
  W += (Wrench() << 3.0, -2.0, 1.5, 120.0, -80.0, 40.0).finished();  // offset
  rig.node.set_wrench(W);
  EXPECT_EQ(rig.control->phase(), ControlPhase::starting);
  ASSERT_TRUE(rig.start());
  EXPECT_LT(rig.now, 700'000) << "start-up (sensor start-up, brake release, tare) took too long";
  rig.run_control_until(rig.now + 200'000);
  const partitions::ControlRecord& r = rig.control->last_record();
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(r.W_tf(i), 0.0, 0.05) << i;
  for (int i = 3; i < 6; ++i) EXPECT_NEAR(r.W_tf(i), 0.0, 10.0) << i;
  // Relays: drives enabled, brakes released.
  EXPECT_EQ(rig.io.out.drive_enable_mask, 0x3F);
  EXPECT_EQ(rig.io.out.brake_release_mask, 0x3F);
}

TEST(ControlPartition, VelocitySubtaskMapsTheTaskTwistToTheJoints) {
  PartitionRig rig("TASK move { task frame: fixed x: velocity 10 mm/s y: velocity -4 mm/s θz: velocity 0.1 rad/s until time > 100 s }");
  ASSERT_TRUE(rig.parsed) << rig.parse_message;
  ASSERT_TRUE(rig.start());
  rig.step_control();
  const JointVec qd = rig.analog.joint_velocities();
  const robot::Kuka361 robot;
  const Twist V_ee = ee_twist_by_differences(robot, rig.encoders.q, qd);
  // Expected: the task-frame twist moved to the end effector by hand: ω the same vector,
  // v_ee = R v_tf + ω × (−p) with p the tf origin in ee.
  const Pose& T = rig.config.tool.T_ee_tcp;
  const Vec3 w_ee = T.linear() * Vec3(0.0, 0.0, 0.1);
  const Vec3 v_tf_at_ee = T.linear() * Vec3(10.0, -4.0, 0.0) + w_ee.cross(-T.translation());
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(V_ee(i), v_tf_at_ee(i), 2e-3) << i;
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(V_ee(3 + i), w_ee(i), 1e-5) << i;
  EXPECT_EQ(rig.control->last_record().dir_type[0], static_cast<std::uint8_t>(tff::ControlType::velocity));
}

TEST(ControlPartition, VariableRelationTurnsTheTaskFrameNotTheEndEffector) {
  PartitionRig rig("TASK turn { task frame: variable x: velocity 5 mm/s θz: velocity 0.2 rad/s until time > 100 s }");
  ASSERT_TRUE(rig.parsed);
  ASSERT_TRUE(rig.start());
  const Pose T0 = rig.control->T_ee_tf();
  const int n = 25;
  for (int i = 0; i < n; ++i) rig.step_control();
  // The end effector does not turn about the tool axis (no skill commands it) ...
  const robot::Kuka361 robot;
  const Twist V_ee = ee_twist_by_differences(robot, rig.encoders.q, rig.analog.joint_velocities());
  const Vec3 tool_axis_ee = rig.control->T_ee_tf().linear().col(2);
  EXPECT_NEAR(V_ee.tail<3>().dot(tool_axis_ee), 0.0, 1e-6);
  // ... while the task frame turns relative to it at the commanded rate, about its own z (the
  // step that started the program ran one cycle already).
  const double angle = 0.2 * 0.01 * n;
  const Mat3 expected = T0.linear() * rot_z(angle);
  EXPECT_LT((rig.control->T_ee_tf().linear() - expected).norm(), 1e-9);
  EXPECT_NEAR(rig.control->last_record().tf_rel_angle, angle + 0.2 * 0.01, 1e-12);
  EXPECT_LT((rig.control->T_ee_tf().translation() - T0.translation()).norm(), 1e-12);
}

TEST(ControlPartition, FixedRelationTurnsTheEndEffector) {
  PartitionRig rig("TASK turn { task frame: fixed θz: velocity 0.2 rad/s until time > 100 s }");
  ASSERT_TRUE(rig.start());
  rig.step_control();
  const robot::Kuka361 robot;
  const Twist V_ee = ee_twist_by_differences(robot, rig.encoders.q, rig.analog.joint_velocities());
  const Vec3 tool_axis_ee = rig.config.tool.T_ee_tcp.linear().col(2);
  EXPECT_NEAR(V_ee.tail<3>().dot(tool_axis_ee), 0.2, 1e-5);
  EXPECT_LT((rig.control->T_ee_tf().linear() - rig.config.tool.T_ee_tcp.linear()).norm(), 1e-15);
}

TEST(ControlPartition, ForceDirectionApproachesWithTheLawOfTable31) {
  PartitionRig rig("TASK approach { task frame: fixed y: force 20 N until y force > 15 N }");
  ASSERT_TRUE(rig.start());
  rig.run_control_until(rig.now + 100'000);
  const partitions::ControlRecord& r = rig.control->last_record();
  // K·k_inv·(F^m − F^d) with F^m ≈ 0: 4 · 0.09 · (0 − 20) = −7.2 mm/s.
  EXPECT_NEAR(r.V_tf_cmd(1), 4.0 * 0.09 * (r.W_tf(1) - 20.0), 1e-9);
  EXPECT_NEAR(r.V_tf_cmd(1), -7.2, 0.05);
  // The until condition: a contact force of 18 N on the sensor along the task frame's y.
  const Pose T_fs_tf = rig.config.force.T_ee_fs.inverse() * rig.config.tool.T_ee_tcp;
  Wrench W_tf = Wrench::Zero();
  W_tf(1) = 18.0;
  rig.node.set_wrench(transform_wrench(T_fs_tf, W_tf));
  rig.run_control_until(rig.now + 2'000'000);
  EXPECT_EQ(rig.control->phase(), ControlPhase::finished);
  EXPECT_EQ(rig.control->reason(), StopReason::program_finished);
}

TEST(ControlPartition, UsesVisionFeaturesAndRejectsStaleOnes) {
  PartitionRig rig("TASK align { task frame: fixed y: feature distance in camera frame 0 mm gain 3/s until time > 100 s }");
  ASSERT_TRUE(rig.start());
  partitions::VisionResult v;
  v.feature[1] = -2.0;
  v.feature_valid[1] = true;
  v.subtask = 0;
  const TimeUs exposure = rig.now - 50'000;
  rig.channels.vision.write(v, exposure);
  rig.step_control();
  // 3/s · (0 − (−2)) = 6 mm/s, from an image 50 ms old.
  EXPECT_NEAR(rig.control->last_record().V_tf_cmd(1), 6.0, 1e-12);
  EXPECT_EQ(rig.control->last_record().vision_age_us, 50'000);
  // The same result 200 ms after the exposure is still used; beyond it, no longer.
  rig.run_control_until(exposure + 200'001);
  EXPECT_NEAR(rig.control->last_record().V_tf_cmd(1), 6.0, 1e-12);
  rig.step_control();
  // Too old for the task's vision policy (hold): not fed to the controller at all, and the
  // velocity set-points are held at 0.
  EXPECT_EQ(rig.control->last_record().V_tf_cmd(1), 0.0);
  EXPECT_TRUE(rig.control->last_record().flags & tff::kFeatureInvalid);
  EXPECT_EQ(rig.control->last_record().vision_age_us, -1);
  EXPECT_EQ(rig.control->vision_use(), safety::VisionUse::hold);
  EXPECT_EQ(rig.control->last_record().speed_scale, 0.0);
}

TEST(ControlPartition, RejectsFeaturesOfAnotherSubtask) {
  PartitionRig rig("TASK align { task frame: fixed y: feature distance in camera frame 0 mm until time > 100 s }");
  ASSERT_TRUE(rig.start());
  partitions::VisionResult v;
  v.feature[1] = -2.0;
  v.feature_valid[1] = true;
  v.subtask = 3;
  rig.channels.vision.write(v, rig.now - 10'000);
  rig.step_control();
  EXPECT_EQ(rig.control->last_record().V_tf_cmd(1), 0.0);
  EXPECT_TRUE(rig.control->last_record().flags & tff::kFeatureInvalid);
}

TEST(ControlPartition, MissingSkillIsAnErrorThatNamesIt) {
  PartitionRig rig(
      "TASK c { with task frame: variable - visual servoing x: velocity 25 mm/sec y: force 30 N θz: track on "
      "velocities with feedforward until relative distance > 550 mm }");
  ASSERT_TRUE(rig.parsed) << rig.parse_message;
  rig.run_control_until(1'500'000);
  EXPECT_EQ(rig.control->phase(), ControlPhase::error);
  EXPECT_EQ(rig.control->reason(), StopReason::skill_missing);
  EXPECT_EQ(rig.control->reason_skill(), SkillId::contour_following);
  for (double v : rig.analog.volts) EXPECT_EQ(v, 0.0);
}

TEST(ControlPartition, UnknownSkillName) {
  PartitionRig rig("TASK c { task frame: fixed skill: juggling until time > 1 s }");
  ASSERT_TRUE(rig.parsed) << rig.parse_message;
  rig.run_control_until(1'500'000);
  EXPECT_EQ(rig.control->phase(), ControlPhase::error);
  EXPECT_EQ(rig.control->reason(), StopReason::skill_unknown);
}

// A skill that exercises every control hook output.
struct FakeSkillState {
  int enters = 0, prepares = 0, finishes = 0;
};
FakeSkillState g_fake;

void fake_enter(void* s, const partitions::ControlContext& ctx) {
  auto* st = static_cast<FakeSkillState*>(s);
  ++st->enters;
  EXPECT_TRUE(ctx.entered);
}
void fake_prepare(void* s, const partitions::ControlContext& ctx, tff::TaskInputs& in, partitions::SkillControlOutput& out) {
  ++static_cast<FakeSkillState*>(s)->prepares;
  EXPECT_NE(ctx.spec, nullptr);
  out.setpoint_scale(0) = 0.5;
  in.feedforward[5] = 0.05;  // the θz direction says `with feedforward`
  in.feedforward_valid[5] = true;
}
void fake_finish(void* s, const partitions::ControlContext&, const tff::ControllerOutput& c, partitions::SkillControlOutput& out) {
  ++static_cast<FakeSkillState*>(s)->finishes;
  EXPECT_NEAR(c.V_tf_cmd(0), 10.0, 1e-12);  // 20 mm/s scaled by the prepare hook
  out.V_tf_add(2) = 1.0;
  out.ee_rotation = true;
  out.ee_omega_z = 0.02;
  out.add_event(7, 1.5);
}
const partitions::SkillHooks kFakeHooks = [] {
  partitions::SkillHooks h;
  h.name = "camera_positioning";
  h.control_state = &g_fake;
  h.control_enter = fake_enter;
  h.control_prepare = fake_prepare;
  h.control_finish = fake_finish;
  return h;
}();

TEST(ControlPartition, SkillHooksContributeToTheCycle) {
  partitions::SkillRegistry reg;
  ASSERT_TRUE(reg.set(SkillId::camera_positioning, &kFakeHooks));
  EXPECT_FALSE(reg.set(SkillId::none, &kFakeHooks));
  g_fake = FakeSkillState{};
  PartitionRig rig(
      "TASK s { task frame: variable skill: camera_positioning x: velocity 20 mm/s θz: velocity 0.1 rad/s with "
      "feedforward until time > 100 s }",
      reg);
  ASSERT_TRUE(rig.parsed) << rig.parse_message;
  ASSERT_TRUE(rig.start());
  const Pose T0 = rig.control->T_ee_tf();
  rig.step_control();
  rig.step_control();
  EXPECT_EQ(g_fake.enters, 1);
  EXPECT_EQ(g_fake.prepares, 3);
  EXPECT_EQ(g_fake.finishes, 3);
  const partitions::ControlRecord& r = rig.control->last_record();
  EXPECT_NEAR(r.V_tf_cmd(0), 10.0, 1e-12);
  EXPECT_NEAR(r.V_tf_cmd(2), 1.0, 1e-12);
  EXPECT_NEAR(r.V_tf_cmd(5), 0.1 + 0.05, 1e-12);  // velocity + feedforward
  EXPECT_EQ(r.feedforward_mask, 1u << 5);
  EXPECT_NEAR(r.ee_omega_z, 0.02, 1e-15);
  ASSERT_EQ(r.event_count, 1);
  EXPECT_EQ(r.event_code[0], 7);
  // The relation absorbs the difference between the task frame's and the end effector's turn.
  EXPECT_NEAR(r.tf_rel_angle, 3 * (0.15 - 0.02) * 0.01, 1e-12);
  EXPECT_LT((rig.control->T_ee_tf().linear() - T0.linear() * rot_z(2 * 0.13 * 0.01)).norm(), 1e-9);
  // The end effector turns about the tool axis at the skill's rate.
  const robot::Kuka361 robot;
  const Twist V_ee = ee_twist_by_differences(robot, rig.encoders.q, rig.analog.joint_velocities());
  EXPECT_NEAR(V_ee.tail<3>().dot(rig.control->T_ee_tf().linear().col(2)), 0.02, 1e-5);
}

TEST(ControlPartition, ForceLimitStopsTheRobot) {
  PartitionRig rig("TASK hold { task frame: fixed y: force 20 N until time > 100 s }");
  rig.config.force.force_limit_n = 100.0;
  rig.config.force.moment_limit_nmm = 40'000.0;  // 150 N at the sensor is 45 000 N·mm at the tool centre
  ASSERT_TRUE(rig.start());
  Wrench W = Wrench::Zero();
  W(0) = 150.0;
  rig.node.set_wrench(W);
  rig.run_control_until(rig.now + 500'000);
  EXPECT_EQ(rig.control->phase(), ControlPhase::stopped);
  EXPECT_EQ(rig.control->reason(), StopReason::safety_trip);
  EXPECT_EQ(rig.control->trip().reason, safety::TripReason::contact_force);
  EXPECT_DOUBLE_EQ(rig.control->trip().limit, 100.0);
}

TEST(ControlPartition, SilentSensorStopsTheRobot) {
  PartitionRig rig("TASK hold { task frame: fixed until time > 100 s }");
  ASSERT_TRUE(rig.start());
  // The sensor stops answering: the node is no longer stepped.
  for (int i = 0; i < 20; ++i) {
    rig.bus.advance_to(rig.now);
    rig.clock.set(rig.now);
    rig.control->step(rig.now);
    rig.now += 10'000;
  }
  EXPECT_EQ(rig.control->phase(), ControlPhase::stopped);
  EXPECT_EQ(rig.control->reason(), StopReason::safety_trip);
  EXPECT_EQ(rig.control->trip().reason, safety::TripReason::ft_sample_stale);
}

TEST(ControlPartition, NoProgramIsAnError) {
  PartitionRig rig("not a program");
  EXPECT_FALSE(rig.parsed);
  rig.step_control();
  EXPECT_EQ(rig.control->phase(), ControlPhase::error);
  EXPECT_EQ(rig.control->reason(), StopReason::no_program);
}

TEST(ControlPartition, PublishesPosesRecordsAndStatus) {
  PartitionRig rig("TASK move { task frame: fixed x: velocity 10 mm/s until time > 100 s }");
  ASSERT_TRUE(rig.start());
  const std::uint32_t steps = rig.control->steps();
  partitions::ControlStatus st;
  ASSERT_NE(rig.channels.status.read(st, rig.now, 1'000'000).status, rt::ReadStatus::no_data);
  EXPECT_EQ(st.steps, steps);
  EXPECT_EQ(st.phase, ControlPhase::running);
  // Every step pushed a pose sample and a record (the rings hold the newest when full).
  EXPECT_EQ(rig.channels.poses.size(), std::min<std::uint32_t>(steps, partitions::kPoseRingCapacity));
  EXPECT_EQ(rig.channels.control_log.dropped(), steps > partitions::kControlLogCapacity ? steps - partitions::kControlLogCapacity : 0u);
}

TEST(ControlPartition, StepDoesNotAllocate) {
  PartitionRig rig("TASK move { task frame: variable x: velocity 10 mm/s y: force 20 N θz: track on velocities until time > 100 s }");
  // Tracking on a robot that does not move (the encoders stand still) turns fast.
  rig.config.safety.supervisor.angular_speed_ceiling_rad_s = 5.0;
  rig.config.safety.task.max_angular_speed_rad_s = 5.0;
  ASSERT_TRUE(rig.start());
  for (int i = 0; i < 10; ++i) {
    rig.run_bus(rig.now);
    rig.clock.set(rig.now);
    EXPECT_NO_ALLOCATION(rig.control->step(rig.now));
    rig.now += 10'000;
  }
  EXPECT_EQ(rig.control->phase(), ControlPhase::running);
}

TEST(SkillRegistry, NamesAndRelations) {
  EXPECT_EQ(partitions::skill_from_name(""), SkillId::none);
  EXPECT_EQ(partitions::skill_from_name("corner_following"), SkillId::corner_following);
  EXPECT_EQ(partitions::skill_from_name("corner"), SkillId::unknown);
  for (int i = 1; i < partitions::kSkillCount; ++i) {
    const auto id = static_cast<SkillId>(i);
    EXPECT_EQ(partitions::skill_from_name(partitions::to_string(id)), id);
  }
  tff::SubtaskSpec s;
  s.relation = tff::TaskFrameRelation::variable_visual_servoing;
  EXPECT_EQ(partitions::skill_for(s), SkillId::contour_following);
  s.skill.assign("alignment", 9);
  EXPECT_EQ(partitions::skill_for(s), SkillId::alignment);
  tff::SubtaskSpec v;
  v.relation = tff::TaskFrameRelation::variable;
  EXPECT_EQ(partitions::skill_for(v), SkillId::none);
}

}  // namespace
}  // namespace visforce::test
