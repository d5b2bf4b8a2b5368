// The conclusion of Table 3.2 / Fig. B.7 / Fig. B.9 on computer-generated circles: every model
// of Appendix B places the contour well, but only the tangent model gives a usable curvature.
// Contour points come from ISEF on rendered 512×512 images, as the CFGUI took them.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "contour_models.hpp"
#include "synthetic_image.hpp"

namespace visforce::contour_fit {
namespace {

struct CircleCase {
  double radius;
};

class CircleModels : public ::testing::TestWithParam<double> {};

TEST_P(CircleModels, OnlyTheTangentModelGivesAUsableCurvature) {
  const double R = GetParam();
  const double uc = 60.0, vc = 255.5;
  const auto img = vision::test::render(512, 512, vision::test::disc(uc, vc, R));
  const int half = static_cast<int>(R * std::sin(55.0 * 3.14159265358979 / 180.0));
  const auto pts = extract_row_points(img.view(), vision::IsefConfig{}, 2, static_cast<int>(vc) - half,
                                      static_cast<int>(vc) + half);
  ASSERT_GT(pts.size(), 100u);
  // Circle centre in image-plane coordinates; travelling upwards along the right side of the
  // disc is counter-clockwise: κ = +1/R.
  const double cx = uc - 255.5, cy = 255.5 - vc;
  const Profile tangent = fit_profile(pts, Model::tangent);
  int first = -1, last = -1;
  for (const auto& s : tangent.samples) {
    if (!s.valid) continue;
    if (first < 0) first = s.index;
    last = s.index;
  }
  ASSERT_GE(first, 0);
  const auto ref = compare_with_circle(tangent, cx, cy, R, true, first, last);
  std::printf("  R = %.0f px, %zu points, kappa = %.3e\n", R, pts.size(), 1.0 / R);
  std::printf("  %-22s %8s %10s %12s %12s\n", "model", "valid", "pos_rms", "theta_rms", "kappa_rel_rms");
  for (Model m : all_models()) {
    const Profile p = fit_profile(pts, m);
    const auto c = compare_with_circle(p, cx, cy, R, true, first, last);
    std::printf("  %-22s %8d %10.4f %12.5f %12.4f\n", to_string(m), c.valid, c.position_rms, c.theta_rms, c.kappa_rel_rms);
    EXPECT_EQ(c.valid, last - first + 1) << to_string(m);
    // Every model places the contour well; the tangent's point carries the sagitta of its
    // 16 px window (mean y²/2R ≈ 0.09 px at R = 150).
    EXPECT_LT(c.position_rms, m == Model::tangent ? 0.15 : 0.05) << to_string(m);
    if (m == Model::tangent) {
      EXPECT_LT(c.kappa_rel_rms, 0.03);
    } else if (m == Model::conic) {
      // A circle is the one contour a conic is made for (Fig. B.3 left); its failure is
      // robustness, tested below.
      EXPECT_LT(c.kappa_rel_rms, 0.05);
    } else if (m == Model::cubic_polynomial || m == Model::param_cubic) {
      // Local cubics over 8 points (Fig. 3.32): several times the tangent model's error.
      EXPECT_GT(c.kappa_rel_rms, 4.0 * ref.kappa_rel_rms) << to_string(m);
    } else {
      // Interpolating polynomials and splines: the curvature is mostly noise (Fig. B.7/B.9).
      EXPECT_GT(c.kappa_rel_rms, 0.5) << to_string(m);
      EXPECT_GT(c.kappa_rel_rms, 20.0 * ref.kappa_rel_rms) << to_string(m);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(FigB7_Fig3_32, CircleModels, ::testing::Values(150.0, 209.0));

TEST(ConicModel, LacksRobustnessOnAContourWithADeflectionPoint) {
  // x = 12·sin(y/40): one point moved by one pixel changes the conic's curvature everywhere;
  // the tangent model's changes only near that point (local support).
  std::vector<Point> pts;
  for (int k = 0; k < 81; ++k) {
    const double y = -80.0 + 2.0 * k;
    pts.push_back({12.0 * std::sin(y / 40.0), y});
  }
  auto moved = pts;
  moved[70].x += 1.0;
  const Profile c0 = fit_profile(pts, Model::conic), c1 = fit_profile(moved, Model::conic);
  const Profile t0 = fit_profile(pts, Model::tangent), t1 = fit_profile(moved, Model::tangent);
  double conic_change = 0, tangent_change = 0;
  for (int k = 10; k <= 40; ++k) {  // far from the moved point
    const auto i = static_cast<std::size_t>(k);
    if (c0.samples[i].valid && c1.samples[i].valid) conic_change = std::max(conic_change, std::fabs(c1.samples[i].kappa - c0.samples[i].kappa));
    tangent_change = std::max(tangent_change, std::fabs(t1.samples[i].kappa - t0.samples[i].kappa));
  }
  std::printf("  far-field |dkappa| after moving one point 1 px: conic %.3e, tangent %.3e\n", conic_change, tangent_change);
  EXPECT_EQ(tangent_change, 0.0);
  EXPECT_GT(conic_change, 1e-4);
}

TEST(ContourModels, ExactCubicIsReproducedAndBadInputIsReported) {
  std::vector<Point> pts;
  for (int k = 0; k < 30; ++k) {
    const double y = -30.0 + 2.0 * k;
    pts.push_back({1e-4 * y * y * y + 0.01 * y * y, y});
  }
  for (Model m : {Model::cubic_polynomial, Model::interp_polynomial}) {
    const Profile p = fit_profile(pts, m);
    for (const auto& s : p.samples) {
      ASSERT_TRUE(s.valid);
      const double y = s.y, d1 = 3e-4 * y * y + 0.02 * y, d2 = 6e-4 * y + 0.02;
      EXPECT_NEAR(s.x, pts[static_cast<std::size_t>(s.index)].x, 1e-8);
      EXPECT_NEAR(s.kappa, -d2 / std::pow(1 + d1 * d1, 1.5), 1e-6) << to_string(m);  // (B.11), θ = -atan(dx/dy)
    }
  }
  // Non-monotonic y: the x(y) models refuse, the parameterised ones work.
  std::vector<Point> loop;
  for (int k = 0; k < 40; ++k) loop.push_back({30.0 * std::cos(0.1 * k), 30.0 * std::sin(0.1 * k)});
  EXPECT_FALSE(fit_profile(loop, Model::natural_spline).note.empty());
  const Profile pc = fit_profile(loop, Model::param_cubic);
  EXPECT_TRUE(pc.samples[20].valid);
  EXPECT_NEAR(pc.samples[20].kappa, 1.0 / 30.0, 1e-3);
  EXPECT_EQ(model_from_string("hermite_spline"), Model::hermite_spline);
  EXPECT_FALSE(model_from_string("nope").has_value());
}

}  // namespace
}  // namespace visforce::contour_fit
