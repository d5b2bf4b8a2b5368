// The book's workpieces: dimensions and curvature profiles checked against hand computation.
#include <gtest/gtest.h>

#include <cmath>

#include "core/units.hpp"
#include "plant/workpieces.hpp"

namespace visforce::emu {
namespace {

TEST(Workpieces, ConstantCurvaturePlateHasTheDocumentedProfile) {
  const Workpiece w = constant_curvature_plate_e2();
  const Contour& c = w.outline;
  const double l1 = 100.0, a1 = 50.0 * kPi / 3, l2 = 50.0, a2 = 100.0 * 2 * kPi / 3, l3 = 50.0,
               a3 = 200.0 * kPi / 3, l4 = 100.0;
  EXPECT_NEAR(w.edge_s_end, l1 + a1 + l2 + a2 + l3 + a3 + l4, 1e-9);
  struct Probe {
    double s, kappa;
  };
  const double s1 = l1, s2 = s1 + a1, s3 = s2 + l2, s4 = s3 + a2, s5 = s4 + l3, s6 = s5 + a3;
  for (const Probe p : {Probe{50.0, 0.0}, Probe{s1 + 1.0, 1.0 / 50}, Probe{s2 - 1.0, 1.0 / 50},
                        Probe{s2 + 25.0, 0.0}, Probe{0.5 * (s3 + s4), -1.0 / 100},
                        Probe{s4 + 10.0, 0.0}, Probe{0.5 * (s5 + s6), 1.0 / 200},
                        Probe{s6 + 50.0, 0.0}}) {
    EXPECT_NEAR(c.at_arc_length(p.s).curvature, p.kappa, 1e-15) << p.s;
  }
  // Headings: 60° after the first arc, −60° after the concave one, 0 at the end.
  EXPECT_NEAR(c.at_arc_length(s2 + 1.0).theta, kPi / 3, 1e-12);
  EXPECT_NEAR(c.at_arc_length(s4 + 1.0).theta, -kPi / 3, 1e-12);
  EXPECT_NEAR(c.at_arc_length(s6 + 1.0).theta, 0.0, 1e-12);
  // End point by hand (the concave arc turns 60° up then 60° down: no net rise): x = 100 + 50 sin60 + 50 cos60 + 2·100 sin60 + 50 cos60 + 200 sin60 + 100.
  const double sin60 = std::sqrt(3.0) / 2;
  const Vec2 end = c.at_arc_length(w.edge_s_end).point;
  EXPECT_NEAR(end.x(), 100 + 50 * sin60 + 25 + 200 * sin60 + 25 + 200 * sin60 + 100, 1e-9);
  EXPECT_NEAR(end.y(), 25 + 50 * sin60 - 50 * sin60 - 100, 1e-9);
  // The concave arc's centre lies on the free side, R along the outward normal: a point 10 mm
  // in from the arc towards its centre is 10 mm outside the object.
  const ContourPoint mid = c.at_arc_length(0.5 * (s3 + s4));
  const Vec2 centre = mid.point + 100.0 * mid.normal;
  for (double ang : {-0.8, -0.3, 0.0, 0.4, 0.9}) {
    const Vec2 dir = Eigen::Rotation2Dd(ang).toRotationMatrix() * (mid.point - centre) / 100.0;
    EXPECT_NEAR(c.signed_distance(centre + 90.0 * dir), 10.0, 1e-9) << ang;
    EXPECT_NEAR(c.signed_distance(centre + 105.0 * dir), -5.0, 1e-9) << ang;
  }
  // The tool-centre path exists on the concave arc (radius 100 > r_t) and points above the edge
  // are inside the plate.
  EXPECT_TRUE(c.inside(Vec2(50.0, 10.0)));
  EXPECT_FALSE(c.inside(Vec2(50.0, -10.0)));
}

TEST(Workpieces, CornerBlockHasASharpConvexCorner) {
  const Workpiece w = corner_block();
  const Contour& c = w.outline;
  EXPECT_NEAR(c.corner_turn(1), 0.5 * kPi, 1e-12);
  // Tool centre r_t = 12.5 around the corner at (200, 0): on the arc, distance 12.5 to the vertex.
  for (double a = -0.5 * kPi; a <= 0.0; a += 0.1) {
    const Vec2 q = Vec2(200.0, 0.0) + 12.5 * Vec2(std::cos(a), std::sin(a));
    const ContourPoint p = c.closest(q);
    EXPECT_NEAR(p.distance, 12.5, 1e-12);
    if (a > -0.5 * kPi + 1e-9 && a < -1e-9) {
      EXPECT_TRUE(p.vertex);
      EXPECT_NEAR(p.theta, a + 0.5 * kPi, 1e-12);  // tangent of the rounded tool path
    }
  }
  EXPECT_TRUE(c.inside(Vec2(190.0, 10.0)));
  EXPECT_FALSE(c.inside(Vec2(210.0, 10.0)));
}

TEST(Workpieces, CornerAngleIsConfigurable) {
  const Workpiece w = corner_block(2.0 * kPi / 3);
  EXPECT_NEAR(w.outline.corner_turn(1), 2.0 * kPi / 3, 1e-12);
  EXPECT_THROW(corner_block(0.0), std::invalid_argument);
}

TEST(Workpieces, SinePlateIsThirtyMillimetresThickWithTheEdgeFirst) {
  const Workpiece w = sine_plate_e1();
  EXPECT_EQ(w.height, 30.0);
  EXPECT_NEAR(w.outline.segment(0).length(), w.edge_s_end, 1e-12);
  // Above the edge: inside.
  EXPECT_TRUE(w.outline.inside(Vec2(0.0, 40.0)));
  EXPECT_FALSE(w.outline.inside(Vec2(0.0, 0.0)));  // on the tool path: 12.5 outside the edge
  EXPECT_NEAR(w.outline.signed_distance(Vec2(225.0, -75.0)), 12.5, 1e-9);
}

TEST(Workpieces, DoorSurfaceGeometry) {
  const DoorSurface d = DoorSurface::car_door(1000.0);
  const Vec2 xs(100.0, 250.0);
  const Vec3 p = d.point(xs);
  EXPECT_NEAR(std::hypot(p.y(), p.z() + 1000.0), 1000.0, 1e-9);
  EXPECT_NEAR((d.unroll(p) - xs).norm(), 0.0, 1e-9);
  EXPECT_NEAR(d.depth(p), 0.0, 1e-9);
  EXPECT_NEAR(d.depth(p - 2.0 * d.normal(xs)), 2.0, 1e-9);
  // A vertical ray from above at y = 300 hits at z = sqrt(R² − y²) − R.
  const double lam = d.intersect(Vec3(50.0, 300.0, 500.0), Vec3(0.0, 0.0, -1.0));
  EXPECT_NEAR(500.0 - lam, std::sqrt(1000.0 * 1000.0 - 300.0 * 300.0) - 1000.0, 1e-9);
  EXPECT_LT(d.intersect(Vec3(0, 0, 500), Vec3(0, 0, 1)), 0.0);
  // The door occupies x in [0, 800], σ in [−400, 400].
  EXPECT_TRUE(d.outline().inside(Vec2(10.0, 0.0)));
  EXPECT_FALSE(d.outline().inside(Vec2(-10.0, 0.0)));
}

}  // namespace
}  // namespace visforce::emu
