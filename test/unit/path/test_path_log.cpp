#include <gtest/gtest.h>

#include <cmath>

#include "core/units.hpp"
#include "no_allocation.hpp"
#include "path/path_log.hpp"

namespace visforce::path {
namespace {

TEST(PathLog, ArcLengthOfAStraightLineIsTheDistance) {
  PathLog log;
  for (int i = 0; i < 10; ++i) EXPECT_EQ(log.append(3.0 * i, 4.0 * i, 0.2, i), AppendResult::appended);
  ASSERT_EQ(log.size(), 10);
  EXPECT_DOUBLE_EQ(log.newest().s, 45.0);
  EXPECT_DOUBLE_EQ(log.at(0).s, 0.0);
}

TEST(PathLog, UnwrapsAnglesAcrossPi) {
  PathLog log;
  // A circle of radius 50 travelled counter-clockwise: the normal angle grows through ±π.
  const double R = 50.0;
  for (int i = 0; i < 100; ++i) {
    const double phi = 0.1 * i;
    const double wrapped = std::remainder(phi, 2.0 * kPi);
    ASSERT_NE(log.append(R * std::cos(phi), R * std::sin(phi), wrapped, i), AppendResult::too_close);
  }
  // Continuous θ: θ(i) - θ(0) = 0.1·i even after several turns past ±π.
  EXPECT_NEAR(log.newest().theta - log.at(0).theta, 9.9, 1e-9);
  // Chord lengths: 2R sin(0.05) per step.
  EXPECT_NEAR(log.newest().s, 99 * 2.0 * R * std::sin(0.05), 1e-9);
}

TEST(PathLog, RefusesEntriesThatDoNotAdvance) {
  PathLog log;
  const double n = -kPi / 2;  // normal −y: travel along +x with the object on the left
  EXPECT_EQ(log.append(0, 0, n, 0), AppendResult::appended);
  EXPECT_EQ(log.append(0.01, 0, n, 1), AppendResult::too_close);
  EXPECT_EQ(log.append(1, 0, n, 2), AppendResult::appended);
  EXPECT_EQ(log.append(0.5, 0.1, n, 3), AppendResult::too_close) << "behind the last entry";
  EXPECT_EQ(log.append(1.02, 0.0, n, 4), AppendResult::too_close);
  EXPECT_EQ(log.append(1.5, 3.0, n, 4), AppendResult::appended) << "sideways but ahead";
  EXPECT_EQ(log.append(2, 0, n, 5), AppendResult::appended);
  EXPECT_EQ(log.append(NAN, 0, n, 6), AppendResult::not_finite);
  EXPECT_EQ(log.size(), 4);
  // The other sense: the object on the right, travel along −x.
  PathLog right;
  right.tangent_sign = -1.0;
  EXPECT_EQ(right.append(0, 0, n, 0), AppendResult::appended);
  EXPECT_EQ(right.append(1, 0, n, 1), AppendResult::too_close);
  EXPECT_EQ(right.append(-1, 0, n, 2), AppendResult::appended);
}

TEST(PathLog, RingDropsTheOldestAndKeepsArcLength) {
  PathLog log;
  EXPECT_NO_ALLOCATION({
    for (int i = 0; i < kPathLogCapacity + 10; ++i) log.append(1.0 * i, 0.0, -kPi / 2, i);
  });
  EXPECT_EQ(log.size(), kPathLogCapacity);
  EXPECT_EQ(log.dropped(), 10);
  EXPECT_DOUBLE_EQ(log.at(0).x, 10.0);
  EXPECT_DOUBLE_EQ(log.at(0).s, 10.0);
  EXPECT_DOUBLE_EQ(log.newest().s, kPathLogCapacity + 9.0);
}

TEST(PathLog, TruncateDropsTheNewest) {
  PathLog log;
  for (int i = 0; i < 10; ++i) log.append(1.0 * i, 0.0, -kPi / 2, i);
  log.truncate(6);
  EXPECT_EQ(log.size(), 6);
  EXPECT_DOUBLE_EQ(log.newest().x, 5.0);
  EXPECT_EQ(log.append(6.0, 0.0, -kPi / 2, 11), AppendResult::appended);
  EXPECT_DOUBLE_EQ(log.newest().s, 6.0);
}

}  // namespace
}  // namespace visforce::path
