// vision/exposure_check.hpp: black and white images are unexposed; exposed scenes pass,
// however dim, plain or partly covered they are.
#include <gtest/gtest.h>

#include <array>
#include <cstdint>

#include "vision/exposure_check.hpp"

namespace visforce::vision {
namespace {

constexpr int kW = 128, kH = 96;
using Pixels = std::array<std::uint8_t, kW * kH>;

Pixels filled(std::uint8_t g) {
  Pixels p;
  p.fill(g);
  return p;
}

ExposureCheck check(const Pixels& p) { return check_exposure(ImageView(p.data(), kW, kH)); }

TEST(ExposureCheck, BlackAndWhiteImagesAreUnexposed) {
  const ExposureCheck black = check(filled(0));
  EXPECT_FALSE(black.exposed);
  EXPECT_EQ(black.samples, (kW / 4) * (kH / 4));
  EXPECT_EQ(black.at_black, black.samples);
  EXPECT_FALSE(check(filled(255)).exposed);
  EXPECT_FALSE(check(filled(3)).exposed);  // a lens cap lets a little through
}

TEST(ExposureCheck, ExposedScenesPassHoweverPlain) {
  EXPECT_TRUE(check(filled(200)).exposed);  // a plain bright plate while searching its edge
  EXPECT_TRUE(check(filled(12)).exposed);   // dim, but above the rail
  // A dark object covering 90 % of a bright scene: 10 % still exposed above the rail.
  Pixels p = filled(200);
  for (int v = 0; v < kH * 9 / 10; ++v)
    for (int u = 0; u < kW; ++u) p[v * kW + u] = 0;
  EXPECT_TRUE(check(p).exposed);
  // 97 % black: unexposed (the threshold is 95 %).
  for (int v = 0; v < kH * 97 / 100 + 1; ++v)
    for (int u = 0; u < kW; ++u) p[v * kW + u] = 0;
  EXPECT_FALSE(check(p).exposed);
}

TEST(ExposureCheck, AnEmptyViewIsNotExposed) {
  EXPECT_FALSE(check_exposure(ImageView()).exposed);
  EXPECT_EQ(check_exposure(ImageView()).samples, 0);
}

}  // namespace
}  // namespace visforce::vision
