// Relative area (3.15)–(3.17), (A.20)–(A.31) on rendered images of known geometry.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "core/units.hpp"
#include "no_allocation.hpp"
#include "synthetic_image.hpp"
#include "vision/relative_area.hpp"

namespace visforce::vision {
namespace {

using test::render;

// Straight contour through the image-plane point (x0, 0) of a w×h image, angle θ from the y
// axis (counter-clockwise), object on the left when travelling "up" along it.
test::TestImage contour_image(int w, int h, double x0, double theta, const test::RenderOptions& o = {}) {
  const double cu = 0.5 * (w - 1) + x0, cv = 0.5 * (h - 1);
  return render(w, h, test::half_plane(cu, cv, kPi / 2 + theta), o);
}

TEST(RelativeArea, OffsetOfAVerticalContourIsExact) {
  // Contour on a pixel boundary: 40 object columns of 64 -> x_p = (40 - 32) = 8 px.
  const auto img = contour_image(64, 64, 8.0, 0.0);
  const auto r = relative_area_contour(img.view());
  ASSERT_TRUE(r.ok());
  EXPECT_DOUBLE_EQ(r->offset, 8.0);
  EXPECT_DOUBLE_EQ(r->theta, 0.0);
  EXPECT_EQ(r->t_ra, 64 * (40 - 24));
  EXPECT_TRUE(r->point_symmetric);
  EXPECT_TRUE(r->crosses_expected_sides);
}

TEST(RelativeArea, AngleErrorCurveOfFigure3_23) {
  // 64×64 computer-generated contour through the centre, 0° to 25° (Fig. 3.23, left).
  double worst = 0.0;
  std::printf("  angle(deg) measured(deg) error(deg)\n");
  for (int k = 0; k <= 25; ++k) {
    const double theta = k * kDeg;
    const auto img = contour_image(64, 64, 0.0, theta);
    const auto r = relative_area_contour(img.view());
    ASSERT_TRUE(r.ok());
    const double err = r->theta - theta;
    worst = std::max(worst, std::fabs(err));
    if (k % 5 == 0) std::printf("  %9.1f %12.3f %10.3f\n", theta / kDeg, r->theta / kDeg, err / kDeg);
    EXPECT_NEAR(r->offset, 0.0, 0.6) << k;
    EXPECT_TRUE(r->point_symmetric) << k;
  }
  std::printf("  worst |error| 0..25 deg on 64x64: %.3f deg\n", worst / kDeg);
  RecordProperty("worst_angle_error_deg", std::to_string(worst / kDeg));
  EXPECT_LT(worst, 0.75 * kDeg);
}

TEST(RelativeArea, MinimumMeasurableAngleShrinksWithImageHeight) {
  // (3.16): one pixel moved from the bottom half to the top half is the smallest change.
  for (int ys : {16, 32, 64, 128, 256}) {
    auto img = contour_image(32, ys, 0.0, 0.0);
    img.mutable_view().at(16, 0) = 10;  // one more object pixel in the top half
    const auto r = relative_area_contour(img.view());
    ASSERT_TRUE(r.ok());
    EXPECT_EQ(r->ys_ra, 1);
    EXPECT_NEAR(std::fabs(r->theta), min_measurable_angle(ys), 1e-15);
    EXPECT_NEAR(min_measurable_angle(ys), std::atan(4.0 / (ys * ys)), 1e-15);
  }
  EXPECT_NEAR(min_measurable_angle(64) / kDeg, 0.0560, 1e-4);
  EXPECT_GT(min_measurable_angle(16), min_measurable_angle(32));
}

TEST(RelativeArea, PointSymmetryAcceptsStraightAndRejectsCurvedContours) {
  for (double deg : {-20.0, -5.0, 0.0, 7.0, 15.0}) {
    const auto img = contour_image(64, 64, 3.3, deg * kDeg);
    const auto r = relative_area_contour(img.view());
    ASSERT_TRUE(r.ok());
    EXPECT_TRUE(r->point_symmetric) << deg << " residual " << r->symmetry_residual;
    EXPECT_DOUBLE_EQ(r->symmetry_threshold, 128.0);  // threshold_1 = 2·y_s
  }
  // Arcs of radius 40 px through the centre (object inside or outside the disc): the
  // relative-area line is a poor model and (A.28) says so.
  for (const bool convex : {true, false}) {
    const double r0 = 40.0;
    const auto sdf = convex ? test::disc(31.5 - r0, 31.5, r0) : test::outside_disc(31.5 + r0, 31.5, r0);
    const auto img = render(64, 64, sdf);
    const auto r = relative_area_contour(img.view());
    ASSERT_TRUE(r.ok());
    EXPECT_FALSE(r->point_symmetric) << "residual " << r->symmetry_residual;
    EXPECT_GT(std::fabs(r->symmetry_residual), 2.0 * 128.0);
  }
}

TEST(RelativeArea, OrientationVariantsMeasureTheSameGeometry) {
  // One straight contour, offset 5 px and angle 12°, seen with the object on each side.
  const double off = 5.0, th = 12.0 * kDeg;
  const int n = 64;
  const double c = 0.5 * (n - 1);
  struct Case {
    ObjectSide side;
    double heading;  // direction with the object on its left
    double u0, v0;
    double offset, theta;
  };
  const Case cases[] = {
      {ObjectSide::left, kPi / 2 + th, c + off, c, off, th},
      {ObjectSide::right, -kPi / 2 + th, c + off, c, off, th},
      // Horizontal contour at y_p = off, angle th from the x axis, object below: travelling
      // in -x direction keeps "below" on the left.
      {ObjectSide::below, kPi + th, c, c - off, off, th},
      {ObjectSide::above, th, c, c - off, off, th},
  };
  for (const Case& k : cases) {
    const auto img = render(n, n, test::half_plane(k.u0, k.v0, k.heading));
    RelativeAreaConfig cfg;
    cfg.side = k.side;
    const auto r = relative_area_contour(img.view(), cfg);
    ASSERT_TRUE(r.ok()) << to_string(k.side);
    EXPECT_NEAR(r->offset, k.offset, 0.5) << to_string(k.side);
    EXPECT_NEAR(r->theta, k.theta, 0.4 * kDeg) << to_string(k.side);
    EXPECT_TRUE(r->point_symmetric) << to_string(k.side);
    EXPECT_TRUE(r->crosses_expected_sides) << to_string(k.side);
  }
}

TEST(RelativeArea, StatusesAndTheFourCornerCheck) {
  std::vector<std::uint8_t> dark(64 * 64, 10), odd(63 * 64, 10);
  EXPECT_EQ(relative_area_contour(ImageView(dark.data(), 64, 64)).error(), RelativeAreaError::no_contour);
  EXPECT_EQ(relative_area_contour(ImageView(odd.data(), 63, 64)).error(), RelativeAreaError::odd_size);
  EXPECT_EQ(relative_area_contour(ImageView()).error(), RelativeAreaError::empty_image);
  // A contour at 60° leaves through the side: the corner check flags it.
  const auto img = contour_image(64, 64, 0.0, 60.0 * kDeg);
  const auto r = relative_area_contour(img.view());
  ASSERT_TRUE(r.ok());
  EXPECT_FALSE(r->crosses_expected_sides);
  EXPECT_STREQ(to_string(RelativeAreaError::no_contour), "no_contour");
}

TEST(SignedAreas, CentredAndDisplacedRectangles) {
  const auto centred = render(64, 64, test::convex_polygon({{15.5, 43.5}, {47.5, 43.5}, {47.5, 19.5}, {15.5, 19.5}}));
  auto a = signed_areas(centred.view());
  ASSERT_TRUE(a.ok());
  EXPECT_EQ(a->xs_ra, 0);
  EXPECT_EQ(a->ys_ra, 0);
  EXPECT_EQ(a->xys_ra, 0);
  EXPECT_EQ(a->object_pixels, 32 * 24);
  // Moved 3 px right and 2 px up: XS = 2·3·24, YS = 2·2·32.
  const auto moved = render(64, 64, test::convex_polygon({{18.5, 41.5}, {50.5, 41.5}, {50.5, 17.5}, {18.5, 17.5}}));
  a = signed_areas(moved.view());
  ASSERT_TRUE(a.ok());
  EXPECT_EQ(a->xs_ra, 2 * 3 * 24);
  EXPECT_EQ(a->ys_ra, 2 * 2 * 32);
  // Rotated counter-clockwise: more object in quadrants 1 and 3.
  const double c = 31.5, ang = 10 * kDeg;
  std::vector<std::pair<double, double>> quad;
  for (auto [x, y] : {std::pair{-20.0, -8.0}, {20.0, -8.0}, {20.0, 8.0}, {-20.0, 8.0}}) {
    quad.push_back({c + std::cos(ang) * x - std::sin(ang) * y, c - (std::sin(ang) * x + std::cos(ang) * y)});
  }
  const auto rotated = render(64, 64, test::convex_polygon(quad));
  a = signed_areas(rotated.view());
  ASSERT_TRUE(a.ok());
  EXPECT_GT(a->xys_ra, 50);
  EXPECT_NEAR(a->xs_ra, 0, 8);
}

TEST(RelativeArea, NoAllocationOn256x256) {
  const auto img = contour_image(256, 256, 10.0, 5.0 * kDeg);
  double sum = 0;
  EXPECT_NO_ALLOCATION({
    sum += relative_area_contour(img.view())->theta;
    sum += signed_areas(img.view())->xs_ra;
  });
  EXPECT_TRUE(std::isfinite(sum));
}

}  // namespace
}  // namespace visforce::vision
