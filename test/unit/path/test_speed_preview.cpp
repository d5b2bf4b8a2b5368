// The path preview of the adaptive cruise speed against closed forms: on a circle the chord from
// the tool to the contour point r_AB away turns with the radius (φ' = 1/R) and κ = 1/R; on a
// straight line both vanish; the look-ahead point lengthens the reach of φ'.
#include <gtest/gtest.h>

#include <cmath>

#include "no_allocation.hpp"
#include "path/speed_preview.hpp"

namespace visforce::path {
namespace {

// A counter-clockwise circle of tool-path radius R: θ (the logged normal) points outwards, the
// contour lies r_t inside (offset_sign = +1), the object on the left of the travel.
PathLog circle_log(double R, double step, int n) {
  PathLog log;
  log.tangent_sign = 1.0;
  for (int i = 0; i < n; ++i) {
    const double u = step * i / R;
    log.append(R * std::cos(u), R * std::sin(u), u, i);
  }
  return log;
}

TEST(SpeedPreview, OnACircleTheEndEffectorTurnsAtOneOverTheRadius) {
  for (double R : {40.0, 60.0, 150.0}) {
    const PathLog log = circle_log(R, 1.5, 200);
    SpeedPreviewConfig cfg;
    cfg.r_AB_mm = 55.0;
    cfg.r_t = 12.5;
    SpeedPreview p;
    EXPECT_NO_ALLOCATION(p = speed_preview(log, 20.0, cfg, nullptr));
    ASSERT_EQ(p.n_kappa, kPreviewStations) << R;
    ASSERT_GE(p.n_turn, 10) << R;
    for (int i = 0; i < p.n_kappa; ++i) EXPECT_NEAR(static_cast<double>(p.kappa[i]), 1.0 / R, 2e-4) << R << " station " << i;
    // The chord between two polylines of 1.5 mm chords: within a percent of the circle's rate.
    for (int i = 0; i < p.n_turn; ++i) EXPECT_NEAR(static_cast<double>(p.ee_turn[i]), 1.0 / R, 0.01 / R) << R << " station " << i;
  }
}

TEST(SpeedPreview, AStraightPathAsksForNoTurn) {
  PathLog log;
  log.tangent_sign = 1.0;
  // Travel along +x: the normal, turned by +90°, is the travel direction, so θ = −π/2.
  for (int i = 0; i < 100; ++i) log.append(2.0 * i, 0.0, -0.5 * 3.14159265358979323846, i);
  const SpeedPreview p = speed_preview(log, 10.0, SpeedPreviewConfig{}, nullptr);
  ASSERT_GT(p.n_turn, 0);
  for (int i = 0; i < p.n_kappa; ++i) EXPECT_NEAR(static_cast<double>(p.kappa[i]), 0.0, 1e-9);
  for (int i = 0; i < p.n_turn; ++i) EXPECT_NEAR(static_cast<double>(p.ee_turn[i]), 0.0, 1e-9);
}

TEST(SpeedPreview, TheLookAheadPointReachesFurtherThanTheLog) {
  // The log ends 70 mm ahead of the tool: the chord's far end leaves the log about 15 mm on.
  PathLog log;
  log.tangent_sign = 1.0;
  for (int i = 0; i < 46; ++i) log.append(2.0 * i, 0.0, -0.5 * 3.14159265358979323846, i);
  const SpeedPreview without = speed_preview(log, 20.0, SpeedPreviewConfig{}, nullptr);
  // The contour beyond the newest entry (90, 0), on its line: 12.5 mm on the object's side of the
  // tool path (normal −y, so the contour is at y = +12.5) and 20 mm further on.
  const Vec2 ahead(110.0, 12.5);
  const SpeedPreview with = speed_preview(log, 20.0, SpeedPreviewConfig{}, &ahead);
  EXPECT_GT(with.n_turn, without.n_turn + 3);
  for (int i = 0; i < with.n_turn; ++i) EXPECT_NEAR(static_cast<double>(with.ee_turn[i]), 0.0, 1e-6);
}

TEST(SpeedPreview, TooShortALogGivesNothing) {
  PathLog log;
  log.append(0.0, 0.0, 0.0, 0);
  const SpeedPreview p = speed_preview(log, 0.0, SpeedPreviewConfig{}, nullptr);
  EXPECT_EQ(p.n_kappa, 0);
  EXPECT_EQ(p.n_turn, 0);
}

TEST(SpeedPreview, LogPointInterpolatesAndClamps) {
  const PathLog log = circle_log(100.0, 2.0, 10);
  const Vec3 mid = log_point_at(log, 0.5 * (log.at(1).s + log.at(2).s));
  EXPECT_NEAR(mid.z(), 0.03, 1e-12);  // θ halfway between entries 1 and 2
  EXPECT_NEAR(mid.x(), 0.5 * (log.at(1).x + log.at(2).x), 1e-12);
  EXPECT_NEAR(log_point_at(log, -5.0).x(), 100.0, 1e-12);
  EXPECT_NEAR(log_point_at(log, 1e6).z(), log.newest().theta, 1e-12);
}

}  // namespace
}  // namespace visforce::path
