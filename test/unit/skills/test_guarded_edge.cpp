#include <gtest/gtest.h>

#include <cmath>

#include "skills/edge_features.hpp"
#include "skills/guarded_approach.hpp"

namespace visforce::skills {
namespace {

TEST(GuardedApproach, BookNumbers) {  // §8.3
  const GuardedApproachConfig cfg;
  // Free space, object not visible: 9 mm/s of force control plus the capped vision part.
  auto o = guarded_approach(cfg, 0.0, ApproachView::clear, 0.0);
  EXPECT_NEAR(o.v_force, 9.0, 1e-12);
  EXPECT_DOUBLE_EQ(o.v_vision, 60.0);
  EXPECT_TRUE(o.capped);
  // Visible, 10 mm away: K_vs·d.
  o = guarded_approach(cfg, 0.0, ApproachView::object, 10.0);
  EXPECT_DOUBLE_EQ(o.v_vision, 30.0);
  EXPECT_FALSE(o.capped);
  // Far: capped.
  EXPECT_DOUBLE_EQ(guarded_approach(cfg, 0.0, ApproachView::object, 100.0).v_vision, 60.0);
  // Zero distance seen: vision stops, force builds the contact; at F = F_d nothing moves.
  o = guarded_approach(cfg, -10.0, ApproachView::object, 0.0);
  EXPECT_DOUBLE_EQ(o.v_vision, 0.0);
  EXPECT_NEAR(o.v_force, 4.0 * 0.075 * 20.0, 1e-12);
  EXPECT_NEAR(guarded_approach(cfg, -30.0, ApproachView::object, -1.0).v, 0.0, 1e-12);
  // Too much force: back off.
  EXPECT_LT(guarded_approach(cfg, -40.0, ApproachView::object, -1.0).v, 0.0);
}

TEST(GuardedApproach, WithoutAUsableViewOnlyTheForcePartApproaches) {
  // A stale vision result, or none from an unexposed (black, white) image, is no measurement,
  // not "the object is far": the approach goes on at the force-only 9 mm/s (found by the fault
  // campaign: a black image read as free space drove the probe into the block at 60 mm/s, hard
  // enough to trip sensor_overload).
  const GuardedApproachConfig cfg;
  const GuardedApproachOutput o = guarded_approach(cfg, 0.0, ApproachView::no_measurement, 0.0);
  EXPECT_DOUBLE_EQ(o.v_vision, 0.0);
  EXPECT_NEAR(o.v, 9.0, 1e-12);
  EXPECT_FALSE(o.capped);
  // In contact it still regulates the force.
  EXPECT_NEAR(guarded_approach(cfg, -30.0, ApproachView::no_measurement, 0.0).v, 0.0, 1e-12);
}

TEST(GuardedApproach, OnceTheForceShowsContactVisionGivesWay) {
  // Found by the fault campaign: an occluder in front of the camera while the probe already
  // pressed on the block read as "no object in view", and the capped 60 mm/s vision part drove
  // the probe into the block until the sensor's moment overloaded.
  const GuardedApproachConfig cfg;
  GuardedApproachOutput o = guarded_approach(cfg, -30.0, ApproachView::clear, 0.0);
  EXPECT_TRUE(o.in_contact);
  EXPECT_DOUBLE_EQ(o.v_vision, 0.0);
  EXPECT_NEAR(o.v, 0.0, 1e-12);
  // A view that still sees distance against a measured contact (a calibration error) too.
  o = guarded_approach(cfg, -20.0, ApproachView::object, 5.0);
  EXPECT_DOUBLE_EQ(o.v_vision, 0.0);
  EXPECT_NEAR(o.v, 4.0 * 0.075 * 10.0, 1e-12);
  // The boundary: half of F_d is contact, just below it is not.
  EXPECT_TRUE(guarded_approach(cfg, -15.0, ApproachView::clear, 0.0).in_contact);
  o = guarded_approach(cfg, -14.9, ApproachView::clear, 0.0);
  EXPECT_FALSE(o.in_contact);
  EXPECT_DOUBLE_EQ(o.v_vision, 60.0);
  // A pull (positive force) is no contact on this axis.
  EXPECT_FALSE(guarded_approach(cfg, 20.0, ApproachView::clear, 0.0).in_contact);
}

TEST(EdgeFeatures, FrameRelativeToTheEdge) {
  vision::ContourScan scan;
  scan.status = vision::ScanStatus::ok;
  vision::CameraIntrinsics cam;
  // Edge 20 px right of the centre at 200 mm: x_cam = 20·0.011·200/6.146 mm (6.10).
  scan.tangent.x_p = 20.0;
  scan.tangent.theta = 0.1;
  const EdgeFeatures f = edge_features(scan, cam, -200.0);
  ASSERT_TRUE(f.valid);
  EXPECT_NEAR(f.distance_mm, -20.0 * 0.011 * 200.0 / 6.146, 1e-9);
  EXPECT_DOUBLE_EQ(f.angle, -0.1);
  EdgeFeatureConfig c;
  c.distance_sign = -1.0;
  c.offset_mm = 5.0;
  EXPECT_NEAR(edge_features(scan, cam, -200.0, c).distance_mm, 20.0 * 0.011 * 200.0 / 6.146 - 5.0, 1e-9);
  scan.status = vision::ScanStatus::no_start_point;
  EXPECT_FALSE(edge_features(scan, cam, -200.0).valid);
}

}  // namespace
}  // namespace visforce::skills
