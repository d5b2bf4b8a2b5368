// ISEF edge location (3.18) on rendered anti-aliased steps at known sub-pixel positions.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "no_allocation.hpp"
#include "vision/image.hpp"
#include "vision/isef.hpp"

namespace visforce::vision {
namespace {

// A row of `n` pixels, dark left of `edge` (pixel j covers [j - 1/2, j + 1/2]), optionally
// blurred by a Gaussian of `blur` px (exact: erf integrated over the pixel) and noisy.
std::vector<float> step_line(int n, double edge, double dark, double bright, double blur = 0.0,
                             double sigma = 0.0, std::mt19937* gen = nullptr) {
  std::vector<float> line(static_cast<std::size_t>(n));
  std::normal_distribution<double> noise(0.0, sigma > 0 ? sigma : 1.0);
  for (int j = 0; j < n; ++j) {
    double cov;
    if (blur <= 0.0) {
      cov = std::clamp(edge - (j - 0.5), 0.0, 1.0);
    } else {
      // Fraction of the pixel that is dark after blurring: average of Φ((edge - x)/σ).
      const int S = 64;
      double s = 0;
      for (int k = 0; k < S; ++k) {
        const double x = j - 0.5 + (k + 0.5) / S;
        s += 0.5 * std::erfc((x - edge) / (blur * std::sqrt(2.0)));
      }
      cov = s / S;
    }
    double g = bright - cov * (bright - dark);
    if (sigma > 0.0 && gen != nullptr) g += noise(*gen);
    line[static_cast<std::size_t>(j)] = static_cast<float>(std::clamp(std::round(g), 0.0, 255.0));
  }
  return line;
}

double max_bias(const IsefConfig& cfg, double blur, double dark = 40, double bright = 200) {
  double worst = 0.0;
  for (int k = 0; k <= 40; ++k) {
    const double edge = 30.0 + (k - 20) / 40.0;
    const auto line = step_line(64, edge, dark, bright, blur);
    const auto e = locate_edge(line, cfg);
    EXPECT_TRUE(e.ok()) << to_string(e.status);
    worst = std::max(worst, std::fabs(e.edge.position - edge));
  }
  return worst;
}

TEST(Isef, DerivativesOfAnIdealStepFollowTheRecursion) {
  // Step between pixels 30 and 31: D1(30) = D1(31) = step height, D2 = ±height·b^k. (3.18)
  const auto line = step_line(64, 30.5, 40, 200);
  std::vector<float> d1(64), d2(64);
  ASSERT_TRUE(isef_derivatives(line, 0.5, d1, d2));
  EXPECT_NEAR(d1[30], 160.0, 1e-3);
  EXPECT_NEAR(d1[31], 160.0, 1e-3);
  EXPECT_NEAR(d1[29], 80.0, 1e-3);
  EXPECT_NEAR(d2[30], 160.0, 1e-3);
  EXPECT_NEAR(d2[31], -160.0, 1e-3);
  EXPECT_NEAR(d2[28], 40.0, 1e-3);
  EXPECT_EQ(d1[0], 0.0f);
  EXPECT_EQ(d1[63], 0.0f);
}

TEST(Isef, SubPixelBiasOfSharpAndBlurredEdges) {
  IsefConfig refined;
  IsefConfig book;
  book.subpixel = SubpixelMethod::zero_crossing;
  const double sharp_refined = max_bias(refined, 0.0);
  const double blurred_refined = max_bias(refined, 0.8);
  const double sharp_book = max_bias(book, 0.0);
  const double blurred_book = max_bias(book, 0.8);
  std::printf("  max |bias| px: d1_moment sharp %.4f blurred %.4f; zero_crossing sharp %.4f blurred %.4f\n",
              sharp_refined, blurred_refined, sharp_book, blurred_book);
  EXPECT_LE(sharp_refined, 0.05);
  EXPECT_LE(blurred_refined, 0.05);
  EXPECT_LE(blurred_book, 0.05);
  // Linear interpolation of D2 alone is biased on a perfectly sharp step (a known property of
  // the (3.18) operator at b = 0.5, ~0.12 px); the moment refinement exists for that reason.
  EXPECT_GT(sharp_book, 0.08);
  EXPECT_LT(sharp_book, 0.15);
}

TEST(Isef, NoiseOfTheEdgePositionStaysWithinTheBooksBand) {
  // Fig. 3.27: ±0.15 px on a still image; here 500 noisy images (σ = 2 grey levels).
  std::mt19937 gen(2024);
  IsefConfig cfg;
  const double edge = 30.3;
  double lo = 1e9, hi = -1e9, sum = 0, sum2 = 0;
  const int trials = 500;
  for (int i = 0; i < trials; ++i) {
    const auto line = step_line(64, edge, 40, 200, 0.5, 2.0, &gen);
    const auto e = locate_edge(line, cfg);
    ASSERT_TRUE(e.ok());
    const double err = e.edge.position - edge;
    lo = std::min(lo, err);
    hi = std::max(hi, err);
    sum += err;
    sum2 += err * err;
  }
  const double mean = sum / trials, sd = std::sqrt(sum2 / trials - mean * mean);
  std::printf("  sigma=2: mean %.4f sd %.4f range [%.3f, %.3f] px\n", mean, sd, lo, hi);
  EXPECT_GT(lo, -0.15);
  EXPECT_LT(hi, 0.15);
  EXPECT_LT(sd, 0.05);
}

TEST(Isef, LowContrastAndStronglyBlurredEdges) {
  std::mt19937 gen(5);
  IsefConfig cfg;
  // 30 grey levels of contrast with σ = 2 noise: still found, unbiased, noise ~ σ/contrast.
  double sum = 0, sum2 = 0;
  const int trials = 300;
  for (int i = 0; i < trials; ++i) {
    const auto line = step_line(64, 25.6, 100, 130, 0.5, 2.0, &gen);
    const auto e = locate_edge(line, cfg);
    ASSERT_TRUE(e.ok());
    const double err = e.edge.position - 25.6;
    sum += err;
    sum2 += err * err;
  }
  const double mean = sum / trials, sd = std::sqrt(sum2 / trials - mean * mean);
  std::printf("  contrast 30, sigma=2: mean %.4f sd %.4f px\n", mean, sd);
  EXPECT_LT(std::fabs(mean), 0.05);
  EXPECT_LT(sd, 0.3);
  // A strongly blurred edge (σ = 2 px) is still found without bias.
  const auto blurred = step_line(64, 33.25, 40, 200, 2.0);
  const auto e = locate_edge(blurred, cfg);
  ASSERT_TRUE(e.ok());
  EXPECT_NEAR(e.edge.position, 33.25, 0.05);
}

TEST(Isef, PolarityWindowAndStatuses) {
  IsefConfig cfg;
  // Flat line: no edge.
  std::vector<float> flat(64, 120.0f);
  EXPECT_EQ(locate_edge(flat, cfg).status, EdgeStatus::no_edge);
  // Step below min_contrast.
  EXPECT_EQ(locate_edge(step_line(64, 30, 100, 108), cfg).status, EdgeStatus::no_edge);
  // A falling edge is invisible to the rising detector and found by the falling one.
  auto falling = step_line(64, 20.25, 200, 40);
  EXPECT_EQ(locate_edge(falling, cfg).status, EdgeStatus::no_edge);
  cfg.polarity = EdgePolarity::bright_to_dark;
  auto e = locate_edge(falling, cfg);
  ASSERT_TRUE(e.ok());
  EXPECT_NEAR(e.edge.position, 20.25, 0.05);
  EXPECT_FALSE(e.edge.rising);
  // Two edges: the search window picks the one inside it.
  cfg.polarity = EdgePolarity::dark_to_bright;
  auto two = step_line(64, 15.4, 40, 200);
  const auto second = step_line(64, 45.7, 40, 200);
  for (int j = 31; j < 64; ++j) two[static_cast<std::size_t>(j)] = second[static_cast<std::size_t>(j)];
  for (int j = 31; j < 64; ++j) if (j < 45) two[static_cast<std::size_t>(j)] = 40.0f;
  e = locate_edge(two, cfg, 38, 54);
  ASSERT_TRUE(e.ok());
  EXPECT_NEAR(e.edge.position, 45.7, 0.05);
  e = locate_edge(two, cfg, 5, 25);
  ASSERT_TRUE(e.ok());
  EXPECT_NEAR(e.edge.position, 15.4, 0.05);
  // Edge at the very start of the line, where (3.18) is undefined.
  EXPECT_NE(locate_edge(step_line(64, 0.7, 40, 200), cfg).status, EdgeStatus::ok);
  // Arguments.
  std::vector<float> tiny(4, 1.0f);
  EXPECT_EQ(locate_edge(tiny, cfg).status, EdgeStatus::line_too_short);
  IsefConfig bad;
  bad.b_isef = 1.0;
  EXPECT_EQ(locate_edge(flat, bad).status, EdgeStatus::invalid_argument);
  EXPECT_EQ(locate_edge(flat, cfg, 40, 20).status, EdgeStatus::invalid_argument);
  EXPECT_STREQ(to_string(EdgeStatus::no_edge), "no_edge");
}

TEST(Isef, LargerBIsefLosesLocality) {
  // A dark bar 4 px wide: the falling edge 4 px before the rising one pulls the estimate more
  // when the filter is wider (larger b_isef).
  auto bar = step_line(64, 32.3, 40, 200);
  for (int j = 0; j < 28; ++j) bar[static_cast<std::size_t>(j)] = 200.0f;
  bar[28] = static_cast<float>(200 - 0.7 * 160);  // bar starts at 28.3
  auto bias = [&](double b) {
    IsefConfig cfg;
    cfg.b_isef = b;
    cfg.subpixel = SubpixelMethod::zero_crossing;
    const auto e = locate_edge(bar, cfg, 30, 40);
    EXPECT_TRUE(e.ok()) << b;
    return std::fabs(e.edge.position - 32.3);
  };
  EXPECT_LT(bias(0.3), bias(0.8));
}

TEST(Isef, NoAllocation) {
  const auto line = step_line(kMaxLineLength, 300.3, 40, 200);
  double p = 0;
  EXPECT_NO_ALLOCATION(p = locate_edge(line, IsefConfig{}).edge.position);
  EXPECT_NEAR(p, 300.3, 0.05);
}

}  // namespace
}  // namespace visforce::vision
