// Alignment features of §5.2: rectangle edge angles by relative area, width and depth, the
// circle/ellipse extents, and the centroid of the calibration circle (§3.9.6).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>

#include "core/units.hpp"
#include "no_allocation.hpp"
#include "synthetic_image.hpp"
#include "vision/alignment_features.hpp"

namespace visforce::vision {
namespace {


// Quadrilateral from image-plane corners (x_p, y_p) of a 256×256 image, counter-clockwise.
test::TestImage quad(const std::array<std::pair<double, double>, 4>& xy) {
  std::vector<std::pair<double, double>> uv;
  for (auto [x, y] : xy) uv.push_back({127.5 + x, 127.5 - y});
  return test::render(256, 256, test::convex_polygon(uv));
}

TEST(Centroid, DarkCircleIsLocatedWithSubPixelAccuracy) {
  std::mt19937 gen(4);
  std::uniform_real_distribution<double> pos(100.0, 150.0);
  for (int i = 0; i < 10; ++i) {
    const double uc = pos(gen), vc = pos(gen);
    test::RenderOptions o;
    o.noise_sigma = 2.0;
    o.seed = static_cast<unsigned>(i);
    const auto img = test::render(256, 256, test::disc(uc, vc, 12.0), o);
    const auto c = centroid(img.view());
    ASSERT_TRUE(c.ok());
    EXPECT_NEAR(c->u, uc, 0.1);
    EXPECT_NEAR(c->v, vc, 0.1);
    EXPECT_NEAR(c->pixels, kPi * 144.0, 20.0);
  }
  std::vector<std::uint8_t> white(64, 255);
  EXPECT_EQ(centroid(ImageView(white.data(), 8, 8)).error(), AlignmentError::no_object);
}

TEST(ObjectExtent, CircleAndEllipseWidthAndHeight) {
  const auto circle = test::render(256, 256, test::disc(127.5, 127.5, 50.0));
  auto e = object_extent(circle.view());
  ASSERT_TRUE(e.ok());
  EXPECT_NEAR(e->width, 100, 1);
  EXPECT_NEAR(e->height, 100, 1);
  EXPECT_EQ(e->delta_h, e->width - e->height);
  const auto ell = test::render(256, 256, test::ellipse(127.5, 127.5, 80.0, 40.0, 0.0));
  e = object_extent(ell.view());
  ASSERT_TRUE(e.ok());
  EXPECT_NEAR(e->width, 160, 1);
  EXPECT_NEAR(e->height, 80, 1);
  EXPECT_NEAR(e->delta_h, 80, 2);
}

TEST(RectangleFeatures, CentredHorizontalRectangle) {
  const auto img = quad({{{-60.0, -30.0}, {60.0, -30.0}, {60.0, 30.0}, {-60.0, 30.0}}});
  const auto f = rectangle_features(img.view());
  ASSERT_TRUE(f.ok()) << to_string(f.error());
  EXPECT_EQ(f->areas.xs_ra, 0);
  EXPECT_EQ(f->areas.ys_ra, 0);
  EXPECT_EQ(f->areas.xys_ra, 0);
  EXPECT_NEAR(f->w_p, 120.0, 0.1);
  EXPECT_NEAR(f->h_p, 60.0, 0.1);
  EXPECT_NEAR(f->x_left, -60.0, 0.05);
  EXPECT_NEAR(f->y_top, 30.0, 0.05);
  for (double a : {f->alpha1, f->alpha2, f->beta1, f->beta2}) EXPECT_NEAR(a, 0.0, 1e-9);
  const CameraIntrinsics cam;
  EXPECT_NEAR(depth_from_width(cam, 40.0, f->w_p), -40.0 * cam.f / (120.0 * cam.mu_p), 0.1);
}

TEST(RectangleFeatures, TrapezoidGivesOpposedSideAngles) {
  // Top wider than bottom (camera rotated about x): the left edge leans one way, the right edge
  // the other, Δα = α1 - α2 != 0 (5.1); top and bottom stay horizontal (Δβ = 0).
  const double lean = 6.0 * kDeg, half_h = 30.0, top = 60.0 + half_h * std::tan(lean), bot = 60.0 - half_h * std::tan(lean);
  const auto img = quad({{{-bot, -half_h}, {bot, -half_h}, {top, half_h}, {-top, half_h}}});
  const auto f = rectangle_features(img.view());
  ASSERT_TRUE(f.ok()) << to_string(f.error());
  // Left edge from (-bot, -h) to (-top, h): leans left going up, θ > 0 (counter-clockwise).
  EXPECT_NEAR(f->alpha1, lean, 0.3 * kDeg);
  EXPECT_NEAR(f->alpha2, -lean, 0.3 * kDeg);
  EXPECT_NEAR(f->delta_alpha, 2 * lean, 0.5 * kDeg);
  EXPECT_NEAR(f->delta_beta, 0.0, 0.3 * kDeg);
  // The same trapezoid turned by 90° drives Δβ instead (5.2): right side longer than left.
  const auto img2 = quad({{{-half_h, -top}, {half_h, -bot}, {half_h, bot}, {-half_h, top}}});
  const auto g = rectangle_features(img2.view());
  ASSERT_TRUE(g.ok()) << to_string(g.error());
  EXPECT_NEAR(g->delta_alpha, 0.0, 0.3 * kDeg);
  EXPECT_NEAR(g->beta1, lean, 0.3 * kDeg);   // bottom edge rises to the right
  EXPECT_NEAR(g->beta2, -lean, 0.3 * kDeg);  // top edge falls to the right
  EXPECT_NEAR(g->delta_beta, 2 * lean, 0.5 * kDeg);
}

TEST(RectangleFeatures, RotatedAndDisplacedRectangleSigns) {
  // Rotated by +8° about the centre and moved right/up: XYS_ra > 0, XS_ra > 0, YS_ra > 0.
  const double a = 8.0 * kDeg;
  std::array<std::pair<double, double>, 4> c;
  const std::pair<double, double> base[4] = {{-60, -30}, {60, -30}, {60, 30}, {-60, 30}};
  for (int i = 0; i < 4; ++i) {
    const auto [x, y] = base[i];
    c[static_cast<std::size_t>(i)] = {std::cos(a) * x - std::sin(a) * y + 6.0, std::sin(a) * x + std::cos(a) * y + 4.0};
  }
  const auto img = quad(c);
  const auto f = rectangle_features(img.view());
  ASSERT_TRUE(f.ok());
  EXPECT_GT(f->areas.xs_ra, 0);
  EXPECT_GT(f->areas.ys_ra, 0);
  EXPECT_GT(f->areas.xys_ra, 0);
  EXPECT_NEAR(f->alpha1, a, 0.3 * kDeg);
  EXPECT_NEAR(f->beta2, a, 0.3 * kDeg);
  // An object touching the border has no edge window.
  const auto big = quad({{{-127.0, -30.0}, {127.0, -30.0}, {127.0, 30.0}, {-127.0, 30.0}}});
  EXPECT_EQ(rectangle_features(big.view()).error(), AlignmentError::edge_out_of_view);
  RectangleFeatures out;
  EXPECT_NO_ALLOCATION(out = *rectangle_features(img.view()));
  EXPECT_NEAR(out.alpha1, a, 0.3 * kDeg);
}


// The trapezoid of the test above, with the left and right edges leaning by ±lean.
test::TestImage trapezoid(double lean, const test::RenderOptions& o = {}) {
  const double half_h = 30.0, top = 60.0 + half_h * std::tan(lean), bot = 60.0 - half_h * std::tan(lean);
  std::vector<std::pair<double, double>> uv;
  for (auto [x, y] : {std::pair{-bot, -half_h}, {bot, -half_h}, {top, half_h}, {-top, half_h}}) {
    uv.push_back({127.5 + x, 127.5 - y});
  }
  return test::render(256, 256, test::convex_polygon(uv), o);
}

TEST(RectangleFeatures, IsefEdgesKeepTheSignConventions) {
  // The ISEF method reports the same angles and edges as relative area on the shapes above.
  RectangleConfig isef;
  isef.edge_method = EdgeMethod::isef_lines;
  isef.window = 48;
  RectangleConfig ra;
  ra.window = 48;
  const double lean = 6.0 * kDeg;
  for (const auto& img : {trapezoid(lean), trapezoid(-lean)}) {
    const auto a = rectangle_features(img.view(), ra);
    const auto b = rectangle_features(img.view(), isef);
    ASSERT_TRUE(a.ok() && b.ok());
    EXPECT_NEAR(b->alpha1, a->alpha1, 0.3 * kDeg);
    EXPECT_NEAR(b->alpha2, a->alpha2, 0.3 * kDeg);
    EXPECT_NEAR(b->beta1, a->beta1, 0.3 * kDeg);
    EXPECT_NEAR(b->beta2, a->beta2, 0.3 * kDeg);
    EXPECT_NEAR(b->x_left, a->x_left, 0.1);
    EXPECT_NEAR(b->x_right, a->x_right, 0.1);
    EXPECT_NEAR(b->y_top, a->y_top, 0.1);
    EXPECT_NEAR(b->y_bottom, a->y_bottom, 0.1);
  }
  const auto img = quad({{{-60.0, -30.0}, {60.0, -30.0}, {60.0, 30.0}, {-60.0, 30.0}}});
  const auto f = rectangle_features(img.view(), isef);
  ASSERT_TRUE(f.ok());
  EXPECT_NEAR(f->x_left, -60.0, 0.05);
  EXPECT_NEAR(f->x_right, 60.0, 0.05);
  EXPECT_NEAR(f->y_top, 30.0, 0.05);
  EXPECT_NEAR(f->y_bottom, -30.0, 0.05);
  RectangleFeatures out;
  EXPECT_NO_ALLOCATION(out = *rectangle_features(img.view(), isef));
  isef.window = kMaxEdgeWindow + 2;
  EXPECT_EQ(rectangle_features(img.view(), isef).error(), AlignmentError::invalid_argument);
}

TEST(RectangleFeatures, IsefEdgesResolveTheSmallLeansOfANearlyAlignedCamera) {
  // Near alignment the sides lean by tenths of a degree; the tilt loop of (5.1)/(5.2) needs
  // Δα there. With grey-level noise (σ = 2) and a slight blur the ISEF lines resolve Δα = 2·lean
  // to within 0.15° (the expected noise: 0.037 px per point over 24 lines 48 px long gives
  // σ(Δα) ≈ 0.045°), where the quantised relative-area angle of a 48-pixel window is off by more
  // than a degree.
  RectangleConfig isef;
  isef.edge_method = EdgeMethod::isef_lines;
  isef.window = 48;
  RectangleConfig ra;
  ra.window = 48;
  double worst_isef = 0.0, worst_ra = 0.0;
  unsigned seed = 1;
  for (double lean_deg : {0.0, 0.1, 0.2, 0.3, 0.5, 0.8}) {
    test::RenderOptions o;
    o.noise_sigma = 2.0;
    o.blur_sigma = 0.7;
    o.seed = seed++;
    const auto img = trapezoid(lean_deg * kDeg, o);
    const auto b = rectangle_features(img.view(), isef);
    const auto a = rectangle_features(img.view(), ra);
    ASSERT_TRUE(b.ok() && a.ok());
    worst_isef = std::max(worst_isef, std::abs(b->delta_alpha - 2.0 * lean_deg * kDeg));
    worst_ra = std::max(worst_ra, std::abs(a->delta_alpha - 2.0 * lean_deg * kDeg));
    EXPECT_NEAR(b->delta_beta, 0.0, 0.15 * kDeg);
  }
  EXPECT_LT(worst_isef, 0.15 * kDeg);
  EXPECT_GT(worst_ra, 5.0 * worst_isef);
  std::printf("worst |Δα error|: ISEF lines %.4f°, relative area %.4f°\n", worst_isef / kDeg, worst_ra / kDeg);
}

}  // namespace
}  // namespace visforce::vision
