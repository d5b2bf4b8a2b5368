// Line fits (6.9) and the first-order curvature fit (3.21), checked against independent
// solutions: exact lines, Eigen's SVD/QR on the same data, and the geometric definition of
// orthogonal regression.
#include <gtest/gtest.h>

#include <Eigen/QR>
#include <Eigen/SVD>
#include <cmath>
#include <random>

#include "core/least_squares.hpp"
#include "core/units.hpp"
#include "no_allocation.hpp"

namespace visforce {
namespace {

TEST(LineFit, ExactLineIsRecoveredByBothMethods) {
  PointSet<16> pts;
  for (int i = -4; i <= 4; ++i) ASSERT_TRUE(pts.push(0.3 * (2.0 * i) - 5.0, 2.0 * i));
  for (auto fit : {fit_line_ols(pts.x(), pts.y()), fit_line_tls(pts.x(), pts.y())}) {
    ASSERT_TRUE(fit.ok());
    EXPECT_NEAR(fit->a, 0.3, 1e-12);
    EXPECT_NEAR(fit->b, -5.0, 1e-12);
    EXPECT_NEAR(fit->rms_residual, 0.0, 1e-12);
    EXPECT_EQ(fit->n, 9);
    EXPECT_NEAR(contour_angle(*fit), -std::atan(0.3), 1e-12);
  }
}

TEST(LineFit, OlsMatchesQrOfTheDesignMatrix) {
  std::mt19937 gen(7);
  std::normal_distribution<double> noise(0.0, 0.4);
  constexpr int n = 11;
  PointSet<n> pts;
  Eigen::Matrix<double, n, 2> A;
  Eigen::Matrix<double, n, 1> X;
  for (int i = 0; i < n; ++i) {
    const double y = 2.0 * (i - 5) + 0.1;
    const double x = -0.7 * y + 12.0 + noise(gen);
    ASSERT_TRUE(pts.push(x, y));
    A(i, 0) = y;  // (6.9): [Y_p 1]·[tan(-θ) x_p]' = X_p
    A(i, 1) = 1.0;
    X(i) = x;
  }
  const Eigen::Vector2d ref = A.colPivHouseholderQr().solve(X);
  const auto fit = fit_line_ols(pts.x(), pts.y());
  ASSERT_TRUE(fit.ok());
  EXPECT_NEAR(fit->a, ref(0), 1e-10);
  EXPECT_NEAR(fit->b, ref(1), 1e-10);
}

TEST(LineFit, TlsMinimisesNormalDistanceLikeTheSmallestSingularVector) {
  std::mt19937 gen(11);
  std::normal_distribution<double> noise(0.0, 0.5);
  constexpr int n = 9;
  PointSet<n> pts;
  Eigen::Matrix<double, n, 2> C;
  for (int i = 0; i < n; ++i) {
    const double t = 3.0 * (i - 4);
    ASSERT_TRUE(pts.push(10.0 + 0.8 * t + noise(gen), -3.0 + 0.6 * t + noise(gen)));
  }
  double mx = 0, my = 0;
  for (int i = 0; i < n; ++i) {
    mx += pts.x()[i] / n;
    my += pts.y()[i] / n;
  }
  for (int i = 0; i < n; ++i) C.row(i) << pts.x()[i] - mx, pts.y()[i] - my;
  Eigen::JacobiSVD<Eigen::Matrix<double, n, 2>> svd(C, Eigen::ComputeFullV);
  const Eigen::Vector2d normal = svd.matrixV().col(1);  // smallest singular vector
  // Line: normal·(p - mean) = 0  =>  x = -(n_y/n_x) y + ...
  const double a_ref = -normal(1) / normal(0);
  const auto fit = fit_line_tls(pts.x(), pts.y());
  ASSERT_TRUE(fit.ok());
  EXPECT_NEAR(fit->a, a_ref, 1e-9);
  EXPECT_NEAR(fit->b, mx - a_ref * my, 1e-9);
  EXPECT_NEAR(fit->rms_residual, svd.singularValues()(1) / std::sqrt(double(n)), 1e-9);
  // Any other slope gives a larger sum of squared normal distances.
  auto cost = [&](double a) {
    double s = 0;
    for (int i = 0; i < n; ++i) {
      const double r = pts.x()[i] - (a * (pts.y()[i] - my) + mx);
      s += r * r / (1 + a * a);
    }
    return s;
  };
  EXPECT_LT(cost(fit->a), cost(fit->a + 1e-3));
  EXPECT_LT(cost(fit->a), cost(fit->a - 1e-3));
}

TEST(LineFit, TlsIsUnbiasedWhereOlsIsNotWithNoiseOnBothCoordinates) {
  // A steep contour (θ = 50°) with equal noise on x and y: OLS of x on y underestimates |a|
  // through the errors in y; TLS does not.
  std::mt19937 gen(3);
  std::normal_distribution<double> noise(0.0, 1.0);
  const double theta = 50.0 * kPi / 180.0, a_true = std::tan(-theta);
  double sum_ols = 0, sum_tls = 0;
  const int trials = 2000;
  for (int k = 0; k < trials; ++k) {
    PointSet<9> pts;
    for (int i = -4; i <= 4; ++i) {
      const double y = 1.5 * i;
      pts.push(a_true * y + noise(gen), y + noise(gen));
    }
    sum_ols += fit_line_ols(pts.x(), pts.y())->a;
    sum_tls += fit_line_tls(pts.x(), pts.y())->a;
  }
  EXPECT_NEAR(sum_tls / trials, a_true, 0.03);
  EXPECT_GT(std::fabs(sum_ols / trials - a_true), 0.05);
}

TEST(LineFit, StatusesForBadInput) {
  const double one[] = {1.0};
  const double xs[] = {1.0, 2.0, 3.0};
  const double same_y[] = {5.0, 5.0, 5.0};
  const double same_x[] = {1.0, 1.0, 1.0};
  const double nan_y[] = {1.0, NAN, 2.0};
  const double near_flat_y[] = {5.0, 5.0 + 1e-6, 5.0 - 1e-6};
  EXPECT_EQ(fit_line_ols(one, one).error(), FitError::too_few_points);
  EXPECT_EQ(fit_line_tls(one, one).error(), FitError::too_few_points);
  EXPECT_EQ(fit_line_ols(xs, one).error(), FitError::size_mismatch);
  EXPECT_EQ(fit_line_ols(xs, same_y).error(), FitError::degenerate);         // horizontal points
  EXPECT_EQ(fit_line_tls(xs, same_y).error(), FitError::ill_conditioned);    // a line, but x ≠ f(y)
  EXPECT_EQ(fit_line_ols(xs, near_flat_y).error(), FitError::ill_conditioned);
  EXPECT_EQ(fit_line_tls(same_x, same_x).error(), FitError::degenerate);     // one point thrice
  EXPECT_EQ(fit_line_tls(xs, nan_y).error(), FitError::not_finite);
  // A vertical contour (all x equal) is the well-conditioned case of x = a·y + b.
  const auto v = fit_line_tls(same_x, xs);
  ASSERT_TRUE(v.ok());
  EXPECT_NEAR(v->a, 0.0, 1e-15);
  EXPECT_NEAR(v->b, 1.0, 1e-15);
  EXPECT_STREQ(to_string(FitError::ill_conditioned), "ill_conditioned");
}

TEST(FirstOrderFit, CurvatureSlopeOfExactAndNoisyData) {
  // θ(i) = κ s(i) + c, (3.21): nine tangents 5 px apart on a circle of radius 209 px.
  const double kappa = 1.0 / 209.0;
  double s[9], th[9];
  for (int i = 0; i < 9; ++i) {
    s[i] = 5.0 * (i - 4) + 100.0;
    th[i] = kappa * s[i] + 0.2;
  }
  const auto fit = fit_first_order(s, th);
  ASSERT_TRUE(fit.ok());
  EXPECT_NEAR(fit->slope, kappa, 1e-15);
  EXPECT_NEAR(fit->intercept, 0.2, 1e-12);
  const auto tls = fit_first_order_tls(s, th, 1000.0);
  ASSERT_TRUE(tls.ok());
  EXPECT_NEAR(tls->slope, kappa, 1e-12);
  EXPECT_NEAR(tls->intercept, 0.2, 1e-9);
  const double same[] = {1, 1, 1, 1, 1, 1, 1, 1, 1};
  EXPECT_EQ(fit_first_order(same, th).error(), FitError::degenerate);
}

TEST(NormalEquations, CubicPolynomialFitMatchesTheGeneratingPolynomial) {
  NormalEquations<4> ne;
  for (int i = 0; i < 20; ++i) {
    const double y = -1.0 + 0.1 * i;
    Eigen::Vector4d row(y * y * y, y * y, y, 1.0);
    ne.add(row, 0.5 * y * y * y - 2.0 * y * y + 0.25 * y + 3.0);
  }
  const auto p = ne.solve();
  ASSERT_TRUE(p.ok());
  EXPECT_NEAR((*p)(0), 0.5, 1e-9);
  EXPECT_NEAR((*p)(1), -2.0, 1e-9);
  EXPECT_NEAR((*p)(2), 0.25, 1e-9);
  EXPECT_NEAR((*p)(3), 3.0, 1e-9);
  NormalEquations<2> flat;
  for (int i = 0; i < 5; ++i) flat.add(Eigen::Vector2d(1.0, 1.0), 2.0);
  EXPECT_EQ(flat.solve().error(), FitError::ill_conditioned);
}

TEST(LeastSquares, NothingAllocates) {
  PointSet<kMaxFitPoints> pts;
  for (int i = 0; i < kMaxFitPoints; ++i) pts.push(0.01 * i, 0.5 * i);
  EXPECT_FALSE(pts.push(0, 0));
  double a = 0;
  EXPECT_NO_ALLOCATION({
    a += fit_line_tls(pts.x(), pts.y())->a;
    a += fit_line_ols(pts.x(), pts.y())->a;
    a += fit_first_order(pts.y(), pts.x())->slope;
  });
  EXPECT_NEAR(a, 0.02 + 0.02 + 0.02, 1e-9);
}

}  // namespace
}  // namespace visforce
