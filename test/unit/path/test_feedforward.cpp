#include <gtest/gtest.h>

#include <cmath>

#include "path/feedforward.hpp"

namespace visforce::path {
namespace {

// Independent geometry: the end effector runs at distance δ = F/k from the tool path on the
// object's side. For a circle of radius R turning left (centre on the left), the end
// effector's radius is R − δ when the object is on the left and R + δ when it is on the right.
TEST(Feedforward, EndEffectorCurvatureOnLeftAndRightTurns) {  // (6.21)
  const double R = 60.0, F = 30.0, k = 13.2, d = F / k;
  // Object on the left (book: task z down).
  EXPECT_NEAR(kappa_end_effector(1.0 / R, F, k, -1.0), 1.0 / (R - d), 1e-12);   // convex, left turn
  EXPECT_NEAR(kappa_end_effector(-1.0 / R, F, k, -1.0), -1.0 / (R + d), 1e-12); // concave, right turn
  // Object on the right (task z up).
  EXPECT_NEAR(kappa_end_effector(-1.0 / R, F, k, +1.0), -1.0 / (R - d), 1e-12); // convex, right turn
  EXPECT_NEAR(kappa_end_effector(1.0 / R, F, k, +1.0), 1.0 / (R + d), 1e-12);   // concave, left turn
  // Printed (6.21) for the book's setup.
  EXPECT_NEAR(kappa_end_effector(0.02, F, k, -1.0), 0.02 / (1.0 - 0.02 * F / k), 1e-12);
  // Guard: a curve tighter than the bend.
  EXPECT_DOUBLE_EQ(kappa_end_effector(1.0 / d, F, k, -1.0), 1.0 / d);
}

// A frame turning left (counter-clockwise seen from above) at rate κ·v rotates about an upward
// z at +κ·v and about a downward z at −κ·v.
TEST(Feedforward, RotationSignFollowsTheTaskFrameZ) {  // (6.18), (6.20)
  EXPECT_DOUBLE_EQ(rotation_feedforward(0.02, 25.0, -1.0), -0.5);  // the book's (6.18)
  EXPECT_DOUBLE_EQ(rotation_feedforward(-0.02, 25.0, -1.0), 0.5);
  EXPECT_DOUBLE_EQ(rotation_feedforward(0.02, 25.0, +1.0), 0.5);   // (3.8)
  EXPECT_DOUBLE_EQ(rotation_feedforward(-0.02, 25.0, +1.0), -0.5);
}

TEST(Feedforward, CornerArc) {  // (7.5)
  const double v = 10.0, r = 12.5, F = 30.0, k = 13.2;
  EXPECT_NEAR(corner_arc_feedforward(v, r, F, k, +1.0, -1.0), -v / (r - F / k), 1e-12);  // printed
  EXPECT_NEAR(corner_arc_feedforward(v, r, F, k, -1.0, -1.0), v / (r - F / k), 1e-12);
  EXPECT_NEAR(corner_arc_feedforward(v, r, F, k, +1.0, +1.0), v / (r - F / k), 1e-12);
  EXPECT_NEAR(corner_arc_feedforward(v, r, 0.0, 0.0, -1.0, +1.0), -v / r, 1e-12);
}

}  // namespace
}  // namespace visforce::path
