// Contour scanner (§6.4.3), tangent model (6.9) and curvature over m tangents (3.21), on
// rendered images, following the book's procedure of Fig. 3.31/3.32: one sub-image per camera
// position along a circle, tangents transformed to a common frame, κ by least squares.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>

#include "core/units.hpp"
#include "no_allocation.hpp"
#include "../../timing/synthetic_images.hpp"
#include "synthetic_image.hpp"
#include "vision/contour_scanner.hpp"
#include "vision/curvature.hpp"

namespace visforce::vision {
namespace {

using test::render;

test::TestImage straight(int n, double x0, double theta, const test::RenderOptions& o = {}) {
  const double c = 0.5 * (n - 1);
  return render(n, n, test::half_plane(c + x0, c, kPi / 2 + theta), o);
}

TEST(ContourScanner, StraightContoursAreMeasuredToSubPixelAccuracy) {
  for (double deg : {-30.0, -10.0, 0.0, 4.0, 25.0}) {
    for (double x0 : {-20.3, 0.0, 7.71}) {
      const auto img = straight(128, x0, deg * kDeg);
      const ContourScan s = scan_contour(img.view());
      ASSERT_TRUE(s.ok()) << to_string(s.status) << " " << deg << " " << x0;
      EXPECT_EQ(s.n_found, 9);
      EXPECT_NEAR(s.tangent.x_p, x0, 0.03) << deg << " " << x0;
      EXPECT_NEAR(s.tangent.theta, deg * kDeg, 0.15 * kDeg) << deg << " " << x0;
      // Points lie on the true line x = tan(-θ)·y + x0 and on rows of one field (even v).
      for (int k = 0; k < s.n_lines; ++k) {
        const ScanPoint& p = s.points[static_cast<std::size_t>(k)];
        EXPECT_NEAR(p.x_p, std::tan(-deg * kDeg) * p.y_p + x0, 0.05);
        EXPECT_EQ(static_cast<int>(p.v) % 2, 0);
      }
    }
  }
}

TEST(ContourScanner, NoiseOnTheTangentParameters) {
  std::mt19937 seeds(3);
  double s2x = 0, s2t = 0;
  const int trials = 40;
  for (int i = 0; i < trials; ++i) {
    test::RenderOptions o;
    o.noise_sigma = 2.0;
    o.seed = seeds();
    const auto img = straight(128, 3.2, 8.0 * kDeg, o);
    const ContourScan s = scan_contour(img.view());
    ASSERT_TRUE(s.ok());
    s2x += (s.tangent.x_p - 3.2) * (s.tangent.x_p - 3.2);
    s2t += (s.tangent.theta - 8.0 * kDeg) * (s.tangent.theta - 8.0 * kDeg);
  }
  const double rx = std::sqrt(s2x / trials), rt = std::sqrt(s2t / trials);
  std::printf("  sigma=2 grey: rms x_p error %.4f px, rms theta error %.4f deg\n", rx, rt / kDeg);
  EXPECT_LT(rx, 0.05);
  EXPECT_LT(rt, 0.3 * kDeg);
}

// The precision figures of bench_vision --precision (docs/vision.md), on the same exact
// generator (test/timing/synthetic_images.hpp: the exact dark area of each pixel, or its
// Gaussian blur; this file's renderer quantises the coverage to 1/supersample², which the step
// area would show): anti-aliased straight edges at 11 sub-pixel shifts and 9 angles (-4°..4°)
// without noise, and the spread of x_p and θ over noisy images (σ = 2 grey levels). Thresholds
// a little above what the step-area scan measures; the OpenCV 3×3 Sobel + parabola baseline
// over the same 9 rows measures angle max 0.0104°, noise 0.0045 px / 0.047° (sharp) and
// 0.39°, 0.0069 px (blur 0.6 px).
TEST(ContourScanner, PrecisionOnSyntheticAntiAliasedEdges) {
  ScanConfig cfg;
  cfg.isef.subpixel = SubpixelMethod::step_area;
  for (double blur : {0.0, 0.6}) {
    ImageBuffer<128, 128> img;
    double shift_max = 0, angle_max = 0, angle_ss = 0;
    int n = 0;
    for (int ia = -4; ia <= 4; ++ia) {
      for (int is = 0; is <= 20; is += 2) {
        const double theta = ia * kDeg, x0 = is * 0.05 - 0.5;
        timing::make_aa_edge(img, x0, theta, blur);
        const ContourScan s = scan_contour(img.view(), cfg);
        ASSERT_TRUE(s.ok()) << to_string(s.status);
        shift_max = std::max(shift_max, std::fabs(s.tangent.x_p - x0));
        const double da = std::fabs(s.tangent.theta - theta) / kDeg;
        angle_max = std::max(angle_max, da);
        angle_ss += da * da;
        ++n;
      }
    }
    std::mt19937_64 rng(17);
    double var_x = 0, var_t = 0;
    int groups = 0;
    for (double deg : {-2.0, 0.0, 2.0}) {
      for (double x0 : {-0.37, 0.03, 0.43}) {
        double sx = 0, sx2 = 0, st = 0, st2 = 0;
        const int images = 100;
        for (int k = 0; k < images; ++k) {
          timing::make_aa_edge(img, x0, deg * kDeg, blur, 2.0, &rng);
          const ContourScan s = scan_contour(img.view(), cfg);
          ASSERT_TRUE(s.ok());
          sx += s.tangent.x_p;
          sx2 += s.tangent.x_p * s.tangent.x_p;
          st += s.tangent.theta;
          st2 += s.tangent.theta * s.tangent.theta;
        }
        var_x += (sx2 - sx * sx / images) / (images - 1);
        var_t += (st2 - st * st / images) / (images - 1);
        ++groups;
      }
    }
    const double noise_x = std::sqrt(var_x / groups), noise_t = std::sqrt(var_t / groups) / kDeg;
    std::printf("  blur %.1f: shift max %.4f px, angle max %.4f rms %.4f deg, noise x_p %.5f px theta %.4f deg\n", blur,
                shift_max, angle_max, std::sqrt(angle_ss / n), noise_x, noise_t);
    if (blur == 0.0) {
      EXPECT_LT(shift_max, 0.003);
      EXPECT_LT(angle_max, 0.021);
      EXPECT_LT(noise_x, 0.0052);
      EXPECT_LT(noise_t, 0.056);
    } else {
      EXPECT_LT(shift_max, 0.010);
      EXPECT_LT(angle_max, 0.065);
      EXPECT_LT(noise_x, 0.0115);
      EXPECT_LT(noise_t, 0.12);
    }
  }
}

TEST(ContourScanner, OlsAndTlsAgreeOnNearVerticalContours) {
  const auto img = straight(128, -4.0, 3.0 * kDeg);
  ScanConfig cfg;
  cfg.use_tls = false;
  const ContourScan ols = scan_contour(img.view(), cfg);
  const ContourScan tls = scan_contour(img.view());
  ASSERT_TRUE(ols.ok());
  ASSERT_TRUE(tls.ok());
  EXPECT_NEAR(ols.tangent.theta, tls.tangent.theta, 1e-3);
  EXPECT_NEAR(ols.tangent.x_p, tls.tangent.x_p, 1e-3);
}

TEST(ContourScanner, TrackingWindowIgnoresASecondEdge) {
  // A second, stronger contour 30 px to the right of the first one is outside the tracking
  // window of every line but the first, which takes the strongest edge on the whole line.
  const double c = 63.5;
  auto sdf = test::union_of(test::half_plane(c - 10, c, kPi / 2),
                            test::intersection(test::half_plane(c + 20, c, kPi / 2), test::half_plane(c + 5, c, -kPi / 2)));
  test::RenderOptions o;
  const auto img = render(128, 128, sdf, o);
  ScanConfig cfg;
  const ContourScan s = scan_contour(img.view(), cfg);
  ASSERT_TRUE(s.ok()) << to_string(s.status);
  // All points on one contour: the first found edge decides which.
  const double x_first = s.points[4].x_p;
  for (int k = 0; k < 9; ++k) EXPECT_NEAR(s.points[static_cast<std::size_t>(k)].x_p, x_first, 0.1);
}

TEST(ContourScanner, Statuses) {
  std::vector<std::uint8_t> flat(128 * 128, 200);
  EXPECT_EQ(scan_contour(ImageView(flat.data(), 128, 128)).status, ScanStatus::no_start_point);
  EXPECT_EQ(scan_contour(ImageView()).status, ScanStatus::invalid_config);
  ScanConfig too_many;
  too_many.n_lines = kMaxScanLines + 1;
  EXPECT_EQ(scan_contour(ImageView(flat.data(), 128, 128), too_many).status, ScanStatus::invalid_config);
  // Contour only in the lower half (object below v = 63): the upper lines are empty.
  const double c = 63.5;
  auto lower = render(128, 128, test::intersection(test::half_plane(c, c, kPi / 2), test::half_plane(0, 63, kPi)));
  ScanConfig seven;
  seven.min_points = 7;
  const ContourScan s = scan_contour(lower.view(), seven);
  EXPECT_EQ(s.status, ScanStatus::too_few_points);
  EXPECT_EQ(s.n_found, 5);
  for (int k = 0; k < 9; ++k) {
    const ScanPoint& p = s.points[static_cast<std::size_t>(k)];
    if (p.v < 63) {
      EXPECT_EQ(p.status, EdgeStatus::no_edge);
    }
  }
  // A jump of 3 px inside the tracking window: the fit residual exposes it.
  auto jump = render(128, 128, test::union_of(test::intersection(test::half_plane(c, c, kPi / 2), test::half_plane(0, 64.5, kPi)),
                                              test::intersection(test::half_plane(c + 4, c, kPi / 2), test::half_plane(0, 64.5, 0.0))));
  EXPECT_EQ(scan_contour(jump.view()).status, ScanStatus::jump);
  EXPECT_STREQ(to_string(ScanStatus::jump), "jump");
}

TEST(ContourScanner, FieldViewScansOnlyOddLines) {
  const auto img = straight(128, 2.5, 5.0 * kDeg);
  const ImageView field = img.view().field(0);  // 128×64, rows 0, 2, 4, ...
  ScanConfig cfg;
  cfg.line_spacing = 1;
  cfg.principal = {63.5, 63.5 / 2.0};  // the frame's principal point in field rows
  const ContourScan s = scan_contour(field, cfg);
  ASSERT_TRUE(s.ok());
  EXPECT_NEAR(s.tangent.x_p, 2.5, 0.05);
  // In field coordinates one row is two frame rows: the slope doubles.
  EXPECT_NEAR(std::tan(-s.tangent.theta), 2.0 * std::tan(-5.0 * kDeg), 2e-3);
}

// One camera image per position along a circle of radius R (pixels), the camera's y axis along
// the travel direction with small pose errors, as the visual servo of §6.4.1 would keep it.
struct CircleRun {
  double kappa = 0.0;
  double kappa_tls = 0.0;
};

CircleRun measure_circle(double R, int m, double ds, double noise_sigma, unsigned seed) {
  std::mt19937 gen(seed);
  std::uniform_real_distribution<double> off(-2.0, 2.0), rot(-3.0 * kDeg, 3.0 * kDeg);
  std::vector<double> s_abs(static_cast<std::size_t>(m)), th(static_cast<std::size_t>(m));
  std::vector<double> xa(static_cast<std::size_t>(m)), ya(static_cast<std::size_t>(m));
  for (int i = 0; i < m; ++i) {
    const double alpha = 0.3 + i * ds / R;
    const double phi = alpha + rot(gen);
    const double radial = off(gen);
    const double cx = (R + radial) * std::cos(alpha), cy = (R + radial) * std::sin(alpha);
    const double cp = std::cos(phi), sp = std::sin(phi);
    auto sdf = [=](double u, double v) {
      const double xp = u - 63.5, yp = 63.5 - v;
      const double x = cx + cp * xp - sp * yp, y = cy + sp * xp + cp * yp;
      return std::hypot(x, y) - R;
    };
    test::RenderOptions o;
    o.noise_sigma = noise_sigma;
    o.seed = seed * 100 + static_cast<unsigned>(i);
    const auto img = render(128, 128, sdf, o);
    const ContourScan s = scan_contour(img.view());
    EXPECT_TRUE(s.ok()) << to_string(s.status);
    // Contour point (x_p, 0) and tangent angle in the common frame.
    xa[static_cast<std::size_t>(i)] = cx + cp * s.tangent.x_p;
    ya[static_cast<std::size_t>(i)] = cy + sp * s.tangent.x_p;
    th[static_cast<std::size_t>(i)] = phi + s.tangent.theta;
  }
  EXPECT_TRUE(arc_lengths(xa, ya, s_abs));
  CircleRun r;
  r.kappa = estimate_curvature(s_abs, th)->kappa;  // (3.21)
  CurvatureConfig tls;
  tls.method = CurvatureMethod::total_least_squares;
  r.kappa_tls = estimate_curvature(s_abs, th, tls)->kappa;
  return r;
}

TEST(Curvature, CircleOfRadius209GivesTheBooksValue) {
  const CircleRun r = measure_circle(209.0, 9, 8.0, 0.0, 1);
  std::printf("  R=209: kappa %.5e (true %.5e, error %.2f %%), TLS %.5e\n", r.kappa, 1 / 209.0,
              100 * (r.kappa * 209.0 - 1), r.kappa_tls);
  EXPECT_NEAR(r.kappa, 4.78e-3, 0.03 * 4.78e-3);
  EXPECT_NEAR(r.kappa_tls, 4.78e-3, 0.03 * 4.78e-3);
}

TEST(Curvature, CircleOfRadius150GivesTheBooksValue) {
  const CircleRun r = measure_circle(150.0, 9, 8.0, 0.0, 2);
  std::printf("  R=150: kappa %.5e (true %.5e, error %.2f %%)\n", r.kappa, 1 / 150.0, 100 * (r.kappa * 150.0 - 1));
  EXPECT_NEAR(r.kappa, 6.67e-3, 0.03 * 6.67e-3);
}

TEST(Curvature, NoisyImagesStayWithinThreePercent) {
  for (unsigned seed = 10; seed < 15; ++seed) {
    const CircleRun r = measure_circle(209.0, 9, 8.0, 2.0, seed);
    EXPECT_NEAR(r.kappa, 1 / 209.0, 0.03 / 209.0) << seed;
  }
}

TEST(Curvature, StraightContourHasNoCurvature) {
  std::vector<double> s, th;
  for (int i = 0; i < 9; ++i) {
    const auto img = straight(128, 0.5 * i - 2.0, 6.0 * kDeg);
    const ContourScan sc = scan_contour(img.view());
    ASSERT_TRUE(sc.ok());
    s.push_back(8.0 * i);
    th.push_back(sc.tangent.theta);
  }
  const auto k = estimate_curvature(s, th);
  ASSERT_TRUE(k.ok());
  EXPECT_LT(std::fabs(k->kappa), 1e-4);
}

TEST(Curvature, UnwrapsAnglesAndRejectsBadInput) {
  // Nine tangents crossing ±π on a circle of radius 10.
  std::vector<double> s, th;
  for (int i = 0; i < 9; ++i) {
    s.push_back(2.0 * i);
    th.push_back(wrap_angle(3.0 + 0.2 * i));
  }
  const auto k = estimate_curvature(s, th);
  ASSERT_TRUE(k.ok());
  EXPECT_NEAR(k->kappa, 0.1, 1e-12);
  EXPECT_EQ(estimate_curvature(std::span<const double>(s.data(), 1), std::span<const double>(th.data(), 1)).error(),
            FitError::too_few_points);
  std::vector<double> same(9, 1.0);
  EXPECT_EQ(estimate_curvature(same, th).error(), FitError::degenerate);
  EXPECT_NEAR(wrap_angle(3 * kPi), kPi, 1e-12);
  EXPECT_NEAR(wrap_angle(-kPi), kPi, 1e-12);
}

TEST(ContourScanner, NoAllocationForOneVisionStep) {
  const auto img = straight(128, 1.0, 2.0 * kDeg);
  double theta = 0;
  EXPECT_NO_ALLOCATION({
    const ContourScan s = scan_contour(img.view());
    theta = s.tangent.theta;
  });
  EXPECT_NEAR(theta, 2.0 * kDeg, 0.2 * kDeg);
}

}  // namespace
}  // namespace visforce::vision

namespace visforce::vision {
namespace {

// A tight arc seen at a steep angle: over the scan's span its sagitta exceeds the straight-line
// model's residual, so (6.9) alone calls it a jump. With min_curve_radius the scan takes the
// second-order fit's tangent at the centre line; it must agree with the tangent of the same
// circle drawn as a straight edge (the half-plane tangent to it at the image centre).
TEST(ContourScanner, TightArcsAtASteepAngleAreCurvesNotJumps) {
  const double c = 63.5, R = 116.0;  // 20.8 mm at 5.6 px/mm
  for (const double phi_deg : {55.0, 65.0, -60.0}) {
    SCOPED_TRACE(phi_deg);
    const double phi = phi_deg * kPi / 180.0;  // outward normal, image-plane sense
    const auto arc = render(128, 128, test::disc(c - R * std::cos(phi), c + R * std::sin(phi), R));
    const auto line = render(128, 128, test::half_plane(c, c, phi + kPi / 2));
    const ContourScan straight = scan_contour(line.view());
    ASSERT_TRUE(straight.ok());
    EXPECT_EQ(scan_contour(arc.view()).status, ScanStatus::jump);  // the book's model
    ScanConfig curved;
    curved.min_curve_radius = 70.0;  // the 12.5 mm tool at 5.6 px/mm
    const ContourScan s = scan_contour(arc.view(), curved);
    ASSERT_TRUE(s.ok()) << to_string(s.status);
    EXPECT_TRUE(s.curved);
    EXPECT_NEAR(s.tangent.x_p, straight.tangent.x_p, 0.3);
    EXPECT_NEAR(std::remainder(s.tangent.theta - straight.tangent.theta, kPi), 0.0, 0.03);  // 1.7°: the 1-D edge search along rows sees a curved edge slightly tilted
  }
}

TEST(ContourScanner, ACornerStaysAJumpWithTheCurveModel) {
  const double c = 63.5;
  ScanConfig curved;
  curved.min_curve_radius = 70.0;
  for (const double turn_deg : {20.0, 30.0, 60.0}) {
    SCOPED_TRACE(turn_deg);
    const double h = 0.5 * turn_deg * kPi / 180.0;
    const auto corner = render(128, 128, test::intersection(test::half_plane(c, c, kPi / 2 - h), test::half_plane(c, c, kPi / 2 + h)));
    const ContourScan s = scan_contour(corner.view(), curved);
    EXPECT_NE(s.status, ScanStatus::ok);
    EXPECT_FALSE(s.curved);
  }
}

}  // namespace
}  // namespace visforce::vision
