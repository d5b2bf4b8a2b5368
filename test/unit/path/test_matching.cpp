#include <gtest/gtest.h>

#include <cmath>

#include "core/units.hpp"
#include "no_allocation.hpp"
#include "path/matching.hpp"

namespace visforce::path {
namespace {

// A circle of radius R about the origin, travelled counter-clockwise (dir = +1) or clockwise
// (dir = -1), logged every `step` mm of arc; θ is the normal's angle (any frame fixed to the
// path rotates at the same rate).
PathLog circle_log(double R, int dir, double step, int n) {
  PathLog log;
  log.tangent_sign = dir;  // the disc inside lies left of counter-clockwise travel
  for (int i = 0; i < n; ++i) {
    const double phi = dir * step * i / R;
    log.append(R * std::cos(phi), R * std::sin(phi), phi, i);
  }
  return log;
}

// The E.1 tool path y = A sin(2πx/P): tangent angle and signed curvature of y(x) for travel
// in +x (independent closed forms).
struct Sine {
  double A = 75.0, P = 300.0;
  double k() const { return 2.0 * kPi / P; }
  double y(double x) const { return A * std::sin(k() * x); }
  double dy(double x) const { return A * k() * std::cos(k() * x); }
  double ddy(double x) const { return -A * k() * k() * std::sin(k() * x); }
  double kappa(double x) const { return ddy(x) / std::pow(1.0 + dy(x) * dy(x), 1.5); }
  double theta(double x) const { return std::atan(dy(x)) - kPi / 2.0; }  // normal to the right
};

TEST(Matching, PredictedPoseMovesAlongTheTangent) {  // (6.17)
  const PlanarPose a{10.0, 20.0, kPi / 6.0};
  const PlanarPose p = predict_tool_pose(a, 25.0, 0.04);
  EXPECT_NEAR(p.x, 10.0 + std::cos(kPi / 6.0), 1e-12);
  EXPECT_NEAR(p.y, 20.0 + std::sin(kPi / 6.0), 1e-12);
  EXPECT_DOUBLE_EQ(p.theta, a.theta);
}

TEST(Matching, ActualToolIsShiftedAlongTheForce) {  // (6.16), plant contract
  // Task frame at θ with ŷ_t away from the object = (sin θ, −cos θ) (task z down): a normal force
  // F_y along ŷ_t gives the printed shift (sin θ, −cos θ)·F_y·k_inv.
  const double th = 0.7, Fy = 30.0, kinv = 0.09;
  const PlanarPose m{1.0, 2.0, th};
  const PlanarPose a = actual_tool_position(m, Fy * std::sin(th), -Fy * std::cos(th), kinv);
  EXPECT_NEAR(a.x, 1.0 + std::sin(th) * Fy * kinv, 1e-12);
  EXPECT_NEAR(a.y, 2.0 - std::cos(th) * Fy * kinv, 1e-12);
}

TEST(Matching, InterpolatesOnAStraightPath) {
  PathLog log;
  for (int i = 0; i < 20; ++i) log.append(2.0 * i, 0.0, -kPi / 2, i);
  PathMatch m{};
  EXPECT_NO_ALLOCATION({ m = match_position(log, 7.3, 0.4).value(); });
  EXPECT_NEAR(m.index, 3.65, 1e-12);
  EXPECT_NEAR(m.s, 7.3, 1e-12);
  EXPECT_NEAR(m.lateral_mm, 0.4, 1e-12);
  EXPECT_NEAR(m.ahead_mm, 38.0 - 7.3, 1e-12);
  EXPECT_EQ(match_position(log, 45.0, 0.0).error(), Status::out_of_range) << "beyond the log";
  EXPECT_EQ(match_position(log, -5.0, 0.0).error(), Status::out_of_range) << "before the log";
  EXPECT_TRUE(match_position(log, 38.5, 0.0).ok()) << "within the overshoot tolerance";
  PathLog one;
  one.append(0, 0, 0, 0);
  EXPECT_EQ(match_position(one, 0.0, 0.0).error(), Status::not_ready);
}

TEST(Matching, MatchesOnACircleFromInsideAndOutside) {
  const PathLog log = circle_log(100.0, +1, 2.0, 100);
  // A point 3 mm outside the circle at polar angle 0.5 rad: arc length 50 mm, lateral -3 (right
  // of the counter-clockwise direction of travel).
  const auto m = match_position(log, 103.0 * std::cos(0.5), 103.0 * std::sin(0.5));
  ASSERT_TRUE(m.ok());
  EXPECT_NEAR(m->s, 50.0, 0.05);  // chords vs arc: 2R sin(step/2R) per step
  EXPECT_NEAR(m->lateral_mm, -3.0, 0.01);
  EXPECT_NEAR(m->theta, 0.5, 1e-3);
}

TEST(Curvature, CirclesTurningLeftAndRight) {  // (3.21), (6.19)
  for (int dir : {+1, -1}) {
    for (double R : {50.0, 100.0, 200.0}) {
      const PathLog log = circle_log(R, dir, 1.5, 60);
      for (int m : {5, 9, 11, 15}) {
        const auto c = curvature_at(log, 30.0, m);
        ASSERT_TRUE(c.ok());
        // Chord lengths are 2R sin(step/2R): the slope over chord length is slightly larger.
        const double expected = dir * (1.5 / R) / (2.0 * R * std::sin(1.5 / (2.0 * R)));
        EXPECT_NEAR(c->fit.kappa, expected, 1e-9) << "R " << R << " m " << m << " dir " << dir;
        EXPECT_EQ(c->asymmetry, 0);
      }
    }
  }
}

TEST(Curvature, SinePathAgainstTheClosedForm) {
  const Sine sine;
  PathLog log;
  for (int i = 0; i <= 400; ++i) {
    const double x = 0.75 * i;  // 0.75..2 mm between entries
    log.append(x, sine.y(x), sine.theta(x), i);
  }
  // At the peaks the curvature is A k² = 0.0329 1/mm; an LS fit over ±4 entries (±2-5 mm of arc)
  // levels the peak by well under 1 %.
  for (double x : {40.0, 75.0, 120.0, 150.0, 225.0}) {
    const auto m = match_position(log, x, sine.y(x));
    ASSERT_TRUE(m.ok());
    const auto c = curvature_at(log, m->index, 9);
    ASSERT_TRUE(c.ok());
    EXPECT_NEAR(c->fit.kappa, sine.kappa(x), 2e-4 + 0.01 * std::abs(sine.kappa(x))) << "x " << x;
  }
  // Sign: at x = 75 the path turns right (y'' < 0).
  EXPECT_LT(sine.kappa(75.0), 0.0);
}

TEST(Curvature, WindowShiftsAtTheEndsOfTheLog) {
  const PathLog log = circle_log(100.0, +1, 1.0, 20);
  const auto c = curvature_at(log, 18.5, 9);
  ASSERT_TRUE(c.ok());
  EXPECT_EQ(c->first, 11);
  EXPECT_LT(c->asymmetry, 0);
  EXPECT_EQ(curvature_at(log, 5.0, 25).error(), Status::not_ready);
  EXPECT_EQ(curvature_at(log, 5.0, 2).error(), Status::not_ready);
}

}  // namespace
}  // namespace visforce::path
