// The hybrid controller: Table 3.1 per direction, the shared sums (4.1)-(4.5), (4.7),
// feedforward, and the tracking error identification (3.11), (3.12), (4.6) against
// independent geometry (contact normals and contact points built with Eigen).
#include <gtest/gtest.h>

#include <cmath>

#include "no_allocation.hpp"
#include "tff/hybrid_controller.hpp"
#include "tff_test_util.hpp"

namespace visforce::tff {
namespace {

SubtaskSpec all_velocity_zero() {
  SubtaskSpec s;
  for (Axis a : kAllAxes) s.direction(a) = velocity_direction(0.0);
  return s;
}

TEST(HybridController, VelocityDirectionsCommandTheirSetPoint) {
  SubtaskSpec s = all_velocity_zero();
  s.direction(Axis::x) = velocity_direction(25.0);
  s.direction(Axis::thz) = velocity_direction(-0.2);
  TaskInputs in;
  in.W_tf << 10, 20, 30, 40, 50, 60;  // ignored by velocity directions
  const ControllerOutput out = compute_command(s, in);
  EXPECT_EQ(out.V_tf_cmd[0], 25.0);
  EXPECT_EQ(out.V_tf_cmd[5], -0.2);
  EXPECT_EQ(out.V_tf_cmd[1], 0.0);
  EXPECT_EQ(out.dir[0].velocity_term, 25.0);
  EXPECT_EQ(out.flags, 0);
}

TEST(HybridController, GuardedApproachOfSection83) {
  // §8.3: K^f = 4/s, k_inv = 0.075 mm/N, F^d = −30 N, free space → v^f = 9 mm/s.
  SubtaskSpec s = all_velocity_zero();
  s.direction(Axis::z) = force_direction(Axis::z, -30.0, 4.0, 0.075);
  TaskInputs in;
  const ControllerOutput out = compute_command(s, in);
  EXPECT_NEAR(out.V_tf_cmd[2], 9.0, 1e-12);
  EXPECT_NEAR(out.dir[2].force_error, 30.0, 1e-12);
  // In contact at the set-point the force term vanishes.
  in.W_tf[2] = -30.0;
  EXPECT_NEAR(compute_command(s, in).V_tf_cmd[2], 0.0, 1e-12);
}

TEST(HybridController, PolarForceAndVisionLaws) {
  SubtaskSpec s = all_velocity_zero();
  s.direction(Axis::thx) = force_direction(Axis::thx, 100.0, 2.0, 1e-4);  // M^d = 100 N·mm
  s.direction(Axis::y) = vision_direction(Axis::y, 1.0, true, 3.0);
  s.direction(Axis::thz) = vision_direction(Axis::thz, 0.05, false, 5.0);
  TaskInputs in;
  in.W_tf[3] = 600.0;
  in.feature[1] = {4.0, true, 40'000};
  in.feature[5] = {-0.15, true, 80'000};
  const ControllerOutput out = compute_command(s, in);
  EXPECT_NEAR(out.V_tf_cmd[3], 2.0 * 1e-4 * (600.0 - 100.0), 1e-15);  // Table 3.1 polar force
  EXPECT_NEAR(out.V_tf_cmd[1], 3.0 * (1.0 - 4.0), 1e-12);             // Table 3.1 vision
  EXPECT_NEAR(out.V_tf_cmd[5], 5.0 * (0.05 + 0.15), 1e-12);
  EXPECT_NEAR(out.dir[1].vision_error, -3.0, 1e-12);
}

TEST(HybridController, SharedForceVisionIsTheSumOfEq41) {
  // (4.1): v_z = K^f (F^m − F^d)/k + K^vs Δz.
  SubtaskSpec s = all_velocity_zero();
  s.direction(Axis::z) = with_vision(force_direction(Axis::z, -30.0, 4.0, 0.075), Axis::z, 0.0,
                                     false, 3.0);
  TaskInputs in;
  in.feature[2] = {-20.0, true, 0};  // 20 mm short of the surface
  ControllerOutput out = compute_command(s, in);
  EXPECT_NEAR(out.dir[2].force_term, 9.0, 1e-12);
  EXPECT_NEAR(out.dir[2].vision_term, 60.0, 1e-12);
  EXPECT_NEAR(out.V_tf_cmd[2], 69.0, 1e-12);
  // Without a valid feature the force part alone remains (the approach just slows down).
  in.feature[2].valid = false;
  out = compute_command(s, in);
  EXPECT_NEAR(out.V_tf_cmd[2], 9.0, 1e-12);
  EXPECT_TRUE(out.dir[2].flags & kFeatureInvalid);
}

TEST(HybridController, ForceWithTangentFeedforwardIsEq43) {
  // (4.3): v_z = K^f (F^m − F^d) k_inv + v_x tan θ_y.
  SubtaskSpec s = all_velocity_zero();
  s.direction(Axis::x) = velocity_direction(20.0);
  s.direction(Axis::z) = with_feedforward(force_direction(Axis::z, -10.0, 4.0, 0.09));
  TaskInputs in;
  in.W_tf[2] = -12.0;
  in.feedforward[2] = tangent_feedforward(20.0, 0.1);
  in.feedforward_valid[2] = true;
  const ControllerOutput out = compute_command(s, in);
  EXPECT_NEAR(out.V_tf_cmd[2], 4.0 * 0.09 * (-12.0 + 10.0) + 20.0 * std::tan(0.1), 1e-12);
  EXPECT_STREQ(form_label(out.dir[2].form, Axis::z), "a2");
}

TEST(HybridController, TrackingWithCurvatureFeedforwardIsEq47) {
  // The planar contour following task of §6.3: θz tracks on velocities with feedforward.
  auto parsed = test::parse_text(test::read_text(test::program_path("planar_contour_following.task")));
  ASSERT_TRUE(parsed.ok);
  const SubtaskSpec& s = parsed.program->subtasks[0];
  TaskInputs in;
  in.W_tf[1] = 35.0;                  // 5 N above the 30 N set-point
  in.V_tf_cmd_prev << 25.0, 2.0, 0, 0, 0, 0;
  const double kappa = 1.0 / 80.0;    // curvature (1/mm)
  in.feedforward[5] = curvature_feedforward(25.0, kappa);
  in.feedforward_valid[5] = true;
  const ControllerOutput out = compute_command(s, in);
  EXPECT_NEAR(out.V_tf_cmd[0], 25.0, 1e-12);
  EXPECT_NEAR(out.V_tf_cmd[1], 4.0 * 0.09 * 5.0, 1e-12);          // (6.2)
  EXPECT_NEAR(out.dir[5].tracking_error, std::atan(2.0 / 25.0), 1e-12);  // (3.12)
  EXPECT_NEAR(out.V_tf_cmd[5], 2.0 * std::atan(2.0 / 25.0) + 25.0 / 80.0, 1e-12);  // (6.7)+(3.8)
  EXPECT_STREQ(form_label(out.dir[5].form, Axis::thz), "p3");
}

TEST(HybridController, RecordsSumToTheCommand) {
  auto parsed = test::parse_text(test::read_text(test::program_path("task_6a.task")));
  ASSERT_TRUE(parsed.ok);
  TaskInputs in;
  in.W_tf << 1, 2, -7, 150, -80, 0;
  in.feature[1] = {0.7, true, 0};
  in.feature[5] = {-0.02, true, 0};
  in.feedforward[5] = 0.03;
  in.feedforward_valid[5] = true;
  const ControllerOutput out = compute_command(parsed.program->subtasks[0], in);
  for (int i = 0; i < kAxisCount; ++i) {
    const DirectionRecord& r = out.dir[i];
    EXPECT_DOUBLE_EQ(r.command, r.velocity_term + r.force_term + r.vision_term +
                                    r.tracking_term + r.feedforward_term);
    EXPECT_EQ(out.V_tf_cmd[i], r.command);
  }
}

TEST(HybridController, UnusableInputsContributeNothingAndSayWhy) {
  SubtaskSpec s = all_velocity_zero();
  s.direction(Axis::y) = vision_direction(Axis::y, 0.0);
  s.direction(Axis::thz) = with_feedforward(vision_direction(Axis::thz, 0.0));
  s.direction(Axis::z) = force_direction(Axis::z, -10.0);
  TaskInputs in;
  in.feature[1] = {5.0, true, 250'000};  // older than the default 200 ms
  in.feature[5] = {0.1, true, 10'000};
  in.feedforward[5] = 1.0;               // not valid
  in.W_tf[2] = std::nan("");
  const ControllerOutput out = compute_command(s, in);
  EXPECT_EQ(out.V_tf_cmd[1], 0.0);
  EXPECT_TRUE(out.dir[1].flags & kFeatureStale);
  EXPECT_NEAR(out.V_tf_cmd[5], -0.3, 1e-12);
  EXPECT_TRUE(out.dir[5].flags & kFeedforwardInvalid);
  EXPECT_EQ(out.V_tf_cmd[2], 0.0);
  EXPECT_TRUE(out.dir[2].flags & kInputNotFinite);
  EXPECT_EQ(out.flags, kFeatureStale | kFeedforwardInvalid | kInputNotFinite);
  ControllerSettings relaxed;
  relaxed.max_feature_age_us = 300'000;
  EXPECT_NEAR(compute_command(s, in, relaxed).V_tf_cmd[1], -15.0, 1e-12);
}

TEST(HybridController, DoesNotAllocate) {
  auto parsed = test::parse_text(test::read_text(test::program_path("planar_contour_following.task")));
  ASSERT_TRUE(parsed.ok);
  TaskInputs in;
  in.V_tf_cmd_prev << 25, 1, 0, 0, 0, 0;
  ControllerOutput out;
  EXPECT_NO_ALLOCATION(out = compute_command(parsed.program->subtasks[0], in));
  EXPECT_NE(out.V_tf_cmd[5], 0.0);
}

// ---- tracking error identification against geometry ----

// A contour in the plane of the tangent/normal axes, at angle φ from the tangent axis
// towards the normal axis; `normal_sign` says on which side the object lies.
struct Contact {
  Vec3 tangent_dir;  // the contour direction in tf
  Vec3 normal_dir;   // the contact normal from the object to the tool
};

Vec3 unit(Axis a) { return Vec3::Unit(index(a) % 3); }

// The angle the task frame must turn about `polar` to bring `t` onto the contour direction:
// sign from the screw sense (t × c)·k.
double required_rotation(Axis t, const Vec3& contour, Axis polar) {
  const Vec3 tv = unit(t);
  const Vec3 k = unit(polar);
  return std::atan2(tv.cross(contour).dot(k), tv.dot(contour));
}

struct TrackCase {
  Axis tangent, normal, polar;
};

class TrackingIdentification : public ::testing::TestWithParam<TrackCase> {};

TEST_P(TrackingIdentification, OnVelocitiesRecoversTheRequiredRotation) {
  const TrackCase c = GetParam();
  const bool cyclic = is_cyclic(c.tangent, c.normal, c.polar);
  for (double phi : {-0.4, -0.05, 0.1, 0.3}) {
    const Vec3 contour = std::cos(phi) * unit(c.tangent) + std::sin(phi) * unit(c.normal);
    // Moving along t at v_t, the force loop must also move along n to stay in contact.
    const double v_t = 20.0;
    const double v_n = v_t * std::tan(phi);
    const auto d = tracking_error_from_velocities(v_t, v_n, cyclic, 5.0);
    ASSERT_TRUE(d.ok());
    EXPECT_NEAR(d.value(), required_rotation(c.tangent, contour, c.polar), 1e-12);
    // Moving backwards gives the same angle.
    EXPECT_NEAR(tracking_error_from_velocities(-v_t, -v_n, cyclic, 5.0).value(), d.value(),
                1e-12);
  }
}

TEST_P(TrackingIdentification, OnForcesRecoversTheRequiredRotation) {
  const TrackCase c = GetParam();
  const bool cyclic = is_cyclic(c.tangent, c.normal, c.polar);
  for (double phi : {-0.4, 0.1, 0.3}) {
    const Vec3 contour = std::cos(phi) * unit(c.tangent) + std::sin(phi) * unit(c.normal);
    const Vec3 k = unit(c.polar);
    for (double side : {1.0, -1.0}) {
      // Frictionless contact: the force is normal to the contour, either side.
      const Vec3 normal = side * k.cross(contour);
      const Vec3 F = 30.0 * normal;
      const auto d = tracking_error_from_forces(F[index(c.tangent) % 3], F[index(c.normal) % 3],
                                                cyclic, 2.0);
      ASSERT_TRUE(d.ok());
      EXPECT_NEAR(d.value(), required_rotation(c.tangent, contour, c.polar), 1e-12);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Axes, TrackingIdentification,
                         ::testing::Values(TrackCase{Axis::x, Axis::y, Axis::thz},   // the book
                                           TrackCase{Axis::y, Axis::x, Axis::thz},   // swapped
                                           TrackCase{Axis::y, Axis::z, Axis::thx},
                                           TrackCase{Axis::z, Axis::y, Axis::thx},
                                           TrackCase{Axis::z, Axis::x, Axis::thy},
                                           TrackCase{Axis::x, Axis::z, Axis::thy}));

TEST(TrackingIdentification, MomentOverForceLocatesTheContactPoint) {
  // (4.6) with the book's axes: tool along z touching an edge, force along y, the contact
  // point offset Δz along the tool gives M_x = −Δz F_y.
  for (const auto& [axis, normal, moment_axis] :
       {std::tuple{Axis::z, Axis::y, Axis::x}, std::tuple{Axis::z, Axis::x, Axis::y},
        std::tuple{Axis::x, Axis::y, Axis::z}, std::tuple{Axis::y, Axis::z, Axis::x}}) {
    for (double offset : {-12.0, 3.5}) {
      for (double f : {25.0, -8.0}) {
        const Vec3 r = offset * unit(axis);  // contact point relative to the tf origin
        const Vec3 F = f * unit(normal);
        const Vec3 M = r.cross(F);
        const bool cyclic = is_cyclic(moment_axis, normal, axis);
        const auto d = tracking_error_from_moment(M[index(moment_axis)], F[index(normal)],
                                                  cyclic, 2.0);
        ASSERT_TRUE(d.ok());
        EXPECT_NEAR(d.value(), offset, 1e-12);
      }
    }
  }
}

TEST(TrackingIdentification, LowSpeedAndLowForceAreIllConditioned) {
  EXPECT_EQ(tracking_error_from_velocities(4.9, 1.0, true, 5.0).error(), Status::ill_conditioned);
  EXPECT_TRUE(tracking_error_from_velocities(5.0, 1.0, true, 5.0).ok());
  EXPECT_EQ(tracking_error_from_velocities(0.0, 0.0, true, 5.0).error(), Status::ill_conditioned);
  EXPECT_EQ(tracking_error_from_forces(3.0, 1.0, true, 2.0).error(), Status::ill_conditioned);
  EXPECT_EQ(tracking_error_from_moment(300.0, -1.5, true, 2.0).error(), Status::ill_conditioned);
  EXPECT_EQ(tracking_error_from_velocities(NAN, 1.0, true, 5.0).error(), Status::invalid_argument);

  // In the controller: no division, Δ = 0, the direction says why.
  auto parsed = test::parse_text(test::read_text(test::program_path("planar_contour_following.task")));
  ASSERT_TRUE(parsed.ok);
  TaskInputs in;
  in.V_tf_cmd_prev << 1.0, 3.0, 0, 0, 0, 0;  // starting: 1 mm/s < 5 mm/s
  const ControllerOutput out = compute_command(parsed.program->subtasks[0], in);
  EXPECT_EQ(out.dir[5].tracking_term, 0.0);
  EXPECT_TRUE(out.dir[5].flags & kTrackingIllConditioned);
  EXPECT_TRUE(std::isfinite(out.V_tf_cmd[5]));
}

TEST(Feedforward, HelpersAreEq34AndEq38) {
  EXPECT_NEAR(tangent_feedforward(10.0, 0.25), 10.0 * std::tan(0.25), 1e-15);
  EXPECT_NEAR(curvature_feedforward(10.0, -1.0 / 100.0), -0.1, 1e-15);  // −v/r
}

}  // namespace
}  // namespace visforce::tff
