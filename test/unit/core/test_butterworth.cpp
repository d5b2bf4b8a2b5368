// 2nd-order Butterworth low-pass (§3.4, Fig. 3.18), checked against values from an independent
// tool, against a design computed a different way (pole mapping), and against its definition.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <random>

#include "core/butterworth.hpp"
#include "core/units.hpp"
#include "no_allocation.hpp"

namespace visforce {
namespace {

struct Reference {
  double fc;
  BiquadCoefficients c;
};

// scipy 1.10.1: `scipy.signal.butter(2, fc, fs=100)` printed with '%.17g' (b0 b1 b2 a1 a2).
constexpr Reference kScipy[] = {
    {2.5, {0.0055427172102806808, 0.011085434420561362, 0.0055427172102806808,
           -1.7786317778245846, 0.80080264666570733}},
    {5.0, {0.020083365564211236, 0.040166731128422471, 0.020083365564211236, -1.5610180758007182,
           0.64135153805756306}},
    {10.0, {0.067455273889071923, 0.13491054777814385, 0.067455273889071923, -1.1429805025399011,
            0.41280159809618877}},
};

void expect_coefficients_near(const BiquadCoefficients& got, const BiquadCoefficients& want,
                              double tol) {
  EXPECT_NEAR(got.b0, want.b0, tol);
  EXPECT_NEAR(got.b1, want.b1, tol);
  EXPECT_NEAR(got.b2, want.b2, tol);
  EXPECT_NEAR(got.a1, want.a1, tol);
  EXPECT_NEAR(got.a2, want.a2, tol);
}

// The same filter designed from its poles: the analogue Butterworth poles Ωa·e^{±j3π/4} with the
// prewarped Ωa = 2·fs·tan(π·fc/fs), mapped by z = (2fs + p)/(2fs − p); the two zeros of the
// bilinear map of a low-pass sit at z = −1; the gain makes H(1) = 1.
BiquadCoefficients design_from_poles(double fs, double fc) {
  const double wa = 2.0 * fs * std::tan(kPi * fc / fs);
  const std::complex<double> p = wa * std::exp(std::complex<double>(0.0, 3.0 * kPi / 4.0));
  const std::complex<double> z = (2.0 * fs + p) / (2.0 * fs - p);
  BiquadCoefficients c;
  c.a1 = -2.0 * z.real();
  c.a2 = std::norm(z);
  const double g = (1.0 + c.a1 + c.a2) / 4.0;
  c.b0 = g;
  c.b1 = 2.0 * g;
  c.b2 = g;
  return c;
}

TEST(Butterworth, CoefficientsEqualScipyForTheBookFilters) {
  for (const auto& ref : kScipy) {
    const auto c = butterworth_lowpass2(100.0, ref.fc);
    ASSERT_TRUE(c.ok());
    expect_coefficients_near(*c, ref.c, 1e-9);
  }
}

TEST(Butterworth, CoefficientsEqualThePoleMappedDesign) {
  for (double fs : {100.0, 250.0, 1000.0}) {
    for (double frac : {0.005, 0.025, 0.05, 0.1, 0.2, 0.3, 0.45}) {
      const auto c = butterworth_lowpass2(fs, frac * fs);
      ASSERT_TRUE(c.ok());
      expect_coefficients_near(*c, design_from_poles(fs, frac * fs), 1e-9);
    }
  }
}

TEST(Butterworth, UnityDcGainAndMinus3dBAtTheCutoff) {
  for (double fc : {2.5, 5.0, 10.0, 33.0}) {
    const auto c = butterworth_lowpass2(100.0, fc);
    ASSERT_TRUE(c.ok());
    EXPECT_NEAR(dc_gain(*c), 1.0, 1e-12);
    EXPECT_NEAR(magnitude_response(*c, 0.0, 100.0), 1.0, 1e-12);
    EXPECT_NEAR(20.0 * std::log10(magnitude_response(*c, fc, 100.0)), -10.0 * std::log10(2.0),
                1e-9);
    // A zero at Nyquist, and the response of a Butterworth is monotonic.
    EXPECT_NEAR(magnitude_response(*c, 50.0, 100.0), 0.0, 1e-9);
    double last = 1.0 + 1e-12;
    for (double f = 0.0; f <= 50.0; f += 0.5) {
      const double m = magnitude_response(*c, f, 100.0);
      EXPECT_LE(m, last);
      last = m;
    }
  }
}

TEST(Butterworth, MagnitudeResponseMatchesComplexEvaluation) {
  const auto c = *butterworth_lowpass2(100.0, 5.0);
  for (double f : {0.3, 1.0, 5.0, 12.0, 40.0}) {
    const std::complex<double> zi = std::exp(std::complex<double>(0.0, -2.0 * kPi * f / 100.0));
    const std::complex<double> h =
        (c.b0 + c.b1 * zi + c.b2 * zi * zi) / (1.0 + c.a1 * zi + c.a2 * zi * zi);
    EXPECT_NEAR(magnitude_response(c, f, 100.0), std::abs(h), 1e-12);
  }
}

TEST(Butterworth, RejectsCutoffsOutsideTheOpenNyquistBand) {
  EXPECT_EQ(butterworth_lowpass2(100.0, 50.0).error(), Status::invalid_argument);
  EXPECT_EQ(butterworth_lowpass2(100.0, 60.0).error(), Status::invalid_argument);
  EXPECT_EQ(butterworth_lowpass2(100.0, 0.0).error(), Status::invalid_argument);
  EXPECT_EQ(butterworth_lowpass2(100.0, -1.0).error(), Status::invalid_argument);
  EXPECT_EQ(butterworth_lowpass2(0.0, 1.0).error(), Status::invalid_argument);
  EXPECT_EQ(butterworth_lowpass2(-100.0, 1.0).error(), Status::invalid_argument);
  EXPECT_EQ(butterworth_lowpass2(NAN, 1.0).error(), Status::invalid_argument);
  EXPECT_EQ(butterworth_lowpass2(100.0, INFINITY).error(), Status::invalid_argument);
  EXPECT_TRUE(butterworth_lowpass2(100.0, 49.9).ok());
}

TEST(Biquad, MatchesTheDirectFormIDifferenceEquation) {
  const auto c = *butterworth_lowpass2(100.0, 2.5);
  Biquad f(c);
  std::mt19937 gen(4);
  std::normal_distribution<double> noise(0.0, 3.0);
  double x1 = 0, x2 = 0, y1 = 0, y2 = 0;
  for (int n = 0; n < 2000; ++n) {
    const double x = 10.0 * std::sin(0.01 * n) + noise(gen);
    const double y = c.b0 * x + c.b1 * x1 + c.b2 * x2 - c.a1 * y1 - c.a2 * y2;
    EXPECT_NEAR(f.step(x), y, 1e-9);
    x2 = x1, x1 = x, y2 = y1, y1 = y;
  }
}

TEST(Biquad, StepResponseSettlesAtTheInputAndTracksAConstantAfterReset) {
  Biquad f(*butterworth_lowpass2(100.0, 5.0));
  double y = 0.0;
  for (int n = 0; n < 300; ++n) y = f.step(7.0);
  EXPECT_NEAR(y, 7.0, 1e-9);
  // Bumpless start: after reset_to(v) a constant input v gives v from the very first sample.
  f.reset_to(-42.5);
  EXPECT_DOUBLE_EQ(f.output(), -42.5);
  for (int n = 0; n < 50; ++n) EXPECT_NEAR(f.step(-42.5), -42.5, 1e-12);
  // Without it the output starts from the old state.
  f.reset_to(0.0);
  EXPECT_LT(std::abs(f.step(-42.5)), 1.0);
}

TEST(Biquad, RetuneKeepsTheOutputContinuous) {
  Biquad f(*butterworth_lowpass2(100.0, 10.0));
  for (int n = 0; n < 400; ++n) f.step(3.0);
  const double before = f.output();
  f.retune(*butterworth_lowpass2(100.0, 2.5));
  EXPECT_NEAR(f.step(3.0), before, 1e-9);
  EXPECT_NEAR(f.coefficients().a1, kScipy[0].c.a1, 1e-12);
}

TEST(WrenchFilter, EqualsSixScalarFiltersAndResetsPerAxis) {
  const auto c = *butterworth_lowpass2(100.0, 10.0);
  WrenchFilter bank(c);
  Biquad scalar[6] = {Biquad(c), Biquad(c), Biquad(c), Biquad(c), Biquad(c), Biquad(c)};
  std::mt19937 gen(5);
  std::uniform_real_distribution<double> u(-50.0, 50.0);
  Wrench start;
  start << 1.0, -2.0, 3.0, 400.0, -500.0, 600.0;
  bank.reset_to(start);
  for (int i = 0; i < 6; ++i) scalar[i].reset_to(start[i]);
  EXPECT_TRUE(bank.output().isApprox(start, 1e-15));
  for (int n = 0; n < 500; ++n) {
    Wrench x;
    for (int i = 0; i < 6; ++i) x[i] = u(gen);
    const Wrench y = bank.step(x);
    for (int i = 0; i < 6; ++i) EXPECT_NEAR(y[i], scalar[i].step(x[i]), 1e-12);
  }
}

TEST(WrenchFilter, StepsWithoutAllocating) {
  WrenchFilter bank(*butterworth_lowpass2(100.0, 2.5));
  Wrench x = Wrench::Constant(5.0), y = Wrench::Zero();
  Biquad f(*butterworth_lowpass2(100.0, 2.5));
  double s = 0.0;
  EXPECT_NO_ALLOCATION({
    bank.reset_to(x);
    for (int n = 0; n < 100; ++n) y = bank.step(x);
    bank.retune(*butterworth_lowpass2(100.0, 5.0));
    for (int n = 0; n < 100; ++n) s += f.step(1.0);
  });
  EXPECT_TRUE(y.isApprox(x, 1e-12));
  EXPECT_GT(s, 0.0);
}

}  // namespace
}  // namespace visforce
