// Loop analysis of §3.3 against the book's numbers and against independent calculations:
// closed forms for the vision loop, a frequency-response phase crossover and a hand-written
// difference-equation simulation for the force loop.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <vector>

#include "core/units.hpp"
#include "no_allocation.hpp"
#include "core/butterworth.hpp"
#include "tff/loop_analysis.hpp"

namespace visforce::tff {
namespace {

using C = std::complex<double>;

Polynomial from_roots(std::initializer_list<C> roots) {
  // Real polynomial with the given roots (complex ones in conjugate pairs), monic.
  std::vector<C> c{1.0};
  for (C r : roots) {
    std::vector<C> n(c.size() + 1, 0.0);
    for (size_t i = 0; i < c.size(); ++i) {
      n[i + 1] += c[i];
      n[i] -= r * c[i];
    }
    c = n;
  }
  Polynomial p;
  p.degree = static_cast<int>(c.size()) - 1;
  for (size_t i = 0; i < c.size(); ++i) p.c[i] = c[i].real();
  return p;
}

TEST(PolynomialRoots, FindsKnownRootsSortedByMagnitude) {
  const Polynomial p = from_roots({0.5, -0.25, C(0.5, 0.5), C(0.5, -0.5), 0.0, 2.0});
  C r[kMaxLoopOrder];
  ASSERT_EQ(polynomial_roots(p, r), 6);
  EXPECT_NEAR(r[0].real(), 2.0, 1e-12);
  EXPECT_NEAR(std::abs(r[1]), std::sqrt(0.5), 1e-12);
  EXPECT_NEAR(std::abs(r[2]), std::sqrt(0.5), 1e-12);
  EXPECT_NEAR(r[1].imag(), 0.5, 1e-12);  // conjugate pair: positive imaginary part first
  EXPECT_NEAR(r[2].imag(), -0.5, 1e-12);
  EXPECT_NEAR(r[3].real(), 0.5, 1e-12);
  EXPECT_NEAR(r[4].real(), -0.25, 1e-12);
  EXPECT_EQ(r[5], C(0.0, 0.0));
}

TEST(PolynomialRoots, HandlesDoubleRootsAndHighDegree) {
  C r[kMaxLoopOrder];
  ASSERT_EQ(polynomial_roots(from_roots({2.0 / 3, 2.0 / 3, -1.0 / 3}), r), 3);
  EXPECT_NEAR(std::abs(r[0] - 2.0 / 3), 0.0, 1e-7);  // a double root: about sqrt(eps)
  EXPECT_NEAR(std::abs(r[1] - 2.0 / 3), 0.0, 1e-7);
  EXPECT_NEAR(r[2].real(), -1.0 / 3, 1e-12);
  // z^19 - 0.5: 19 roots of magnitude 0.5^(1/19).
  Polynomial p;
  p.degree = 19;
  p.c[19] = 1.0;
  p.c[0] = -0.5;
  ASSERT_EQ(polynomial_roots(p, r), 19);
  for (int i = 0; i < 19; ++i) EXPECT_NEAR(std::abs(r[i]), std::pow(0.5, 1.0 / 19), 1e-12);
}

TEST(ForceLoopModel, FeedbackHoldsTheDelayAndTheCoreButterworthFilter) {
  const auto m = force_loop_model({1.0, 100.0, 2.5, 1});
  ASSERT_TRUE(m.ok());
  const auto f = butterworth_lowpass2(100.0, 2.5);
  ASSERT_TRUE(f.ok());
  // nh = b0 z^2 + b1 z + b2, dh = z (z^2 + a1 z + a2)
  EXPECT_EQ(m->nh.degree, 2);
  EXPECT_EQ(m->nh.c[2], f->b0);
  EXPECT_EQ(m->nh.c[0], f->b2);
  EXPECT_EQ(m->dh.degree, 3);
  EXPECT_EQ(m->dh.c[3], 1.0);
  EXPECT_EQ(m->dh.c[2], f->a1);
  EXPECT_EQ(m->dh.c[1], f->a2);
  EXPECT_EQ(m->dh.c[0], 0.0);
  EXPECT_NEAR(f->b0, 0.0055427172102806808, 1e-15);  // scipy.signal.butter(2, 2.5, fs=100)
}

// ---- vision loop, Fig. 3.13 ----

TEST(VisionLoop, BookNumbers) {
  const auto k1 = analyse_vision_loop({1.0, 25.0, 2});
  ASSERT_TRUE(k1.ok());
  EXPECT_NEAR(k1->gain_margin, 15.45, 0.005);  // §3.3.1: GM = 15.45 at K = 1
  EXPECT_NEAR(k1->critical_gain, 3.7, 0.01);   // critically damped at K = 3.7
  const auto k5 = analyse_vision_loop({5.0, 25.0, 2});
  ASSERT_TRUE(k5.ok());
  EXPECT_NEAR(k5->overshoot_pct, 4.0, 0.05);  // 4 % overshoot at K = 5
  EXPECT_NEAR(k5->gain_margin, 3.0, 0.1);     // GM ≈ 3
  EXPECT_NEAR(k5->bandwidth_hz, 1.75, 0.1);   // footnote 12: 1.75 Hz
  const auto k37 = analyse_vision_loop({3.7, 25.0, 2});
  ASSERT_TRUE(k37.ok());
  EXPECT_NEAR(k37->bandwidth_hz, 1.0, 0.1);  // footnote 12: 1 Hz
  EXPECT_LT(k37->overshoot_pct, 1e-6);
}

TEST(VisionLoop, ClosedFormsForAnyDelay) {
  // z^d (z - 1) + K T = 0. On the unit circle the phase condition gives ω = π/(2d + 1) and
  // K_m T = 2 sin(ω/2); the breakaway of the real locus is at z = d/(d + 1).
  for (int d : {1, 2, 3, 5}) {
    for (double rate : {25.0, 30.0, 12.5}) {
      const double T = 1.0 / rate;
      const auto r = analyse_vision_loop({1.0, rate, d});
      ASSERT_TRUE(r.ok());
      const double km = 2.0 * std::sin(kPi / (2.0 * (2 * d + 1))) / T;
      EXPECT_NEAR(r->marginal_gain, km, 1e-9 * km) << "d=" << d << " rate=" << rate;
      const double zb = d / (d + 1.0);
      const double kc = std::pow(zb, d) * (1.0 - zb) / T;
      EXPECT_NEAR(r->critical_gain, kc, 1e-6 * kc) << "d=" << d << " rate=" << rate;
    }
  }
}

TEST(VisionLoop, PolesSolveTheCharacteristicEquation) {
  const auto r = analyse_vision_loop({2.0, 25.0, 2});
  ASSERT_TRUE(r.ok());
  ASSERT_EQ(r->pole_count, 3);
  for (int i = 0; i < 3; ++i) {
    const C z = r->poles[i];
    EXPECT_NEAR(std::abs(z * z * (z - 1.0) + 2.0 * 0.04), 0.0, 1e-14);
  }
  EXPECT_TRUE(r->stable);
  EXPECT_FALSE(analyse_vision_loop({16.0, 25.0, 2})->stable);
}

// Independent step response of the vision loop: u[k] = K (1 - y[k-d]), y[k+1] = y[k] + T u[k].
double vision_overshoot(double K, double T, int d) {
  std::vector<double> y(20000, 0.0);
  double peak = 0;
  for (size_t k = 0; k + 1 < y.size(); ++k) {
    const double fb = k >= static_cast<size_t>(d) ? y[k - d] : 0.0;
    y[k + 1] = y[k] + T * K * (1.0 - fb);
    peak = std::max(peak, y[k + 1]);
  }
  return (peak - 1.0) * 100.0;
}

TEST(VisionLoop, OvershootMatchesADirectSimulation) {
  for (double K : {4.0, 5.0, 7.0, 10.0}) {
    const auto r = analyse_vision_loop({K, 25.0, 2});
    ASSERT_TRUE(r.ok());
    EXPECT_NEAR(r->overshoot_pct, vision_overshoot(K, 0.04, 2), 1e-6) << "K=" << K;
  }
}

// ---- force loop, Fig. 3.15 ----

// Independent step response: the robot integrates K (r - f), the contact force follows the
// position (k · k_inv = 1), the feedback sees it one sample late through the filter.
double force_overshoot(double K, double fs, double fc) {
  const auto f = butterworth_lowpass2(fs, fc);
  const double T = 1.0 / fs;
  double x = 0, x_prev = 0;            // force (robot position · k) now and one sample ago
  double d1 = 0, d2 = 0, y1 = 0, y2 = 0;  // filter input/output history
  double peak = 0;
  for (int k = 0; k < 20000; ++k) {
    const double in = x_prev;  // unit delay
    const double yf = f->b0 * in + f->b1 * d1 + f->b2 * d2 - f->a1 * y1 - f->a2 * y2;
    d2 = d1;
    d1 = in;
    y2 = y1;
    y1 = yf;
    x_prev = x;
    x += T * K * (1.0 - yf);
    peak = std::max(peak, x);
  }
  return (peak - 1.0) * 100.0;
}

// Gain margin from the frequency response: 1 / |L(e^{jωT})| where its phase is −180°.
double force_gain_margin(double K, double fs, double fc, int delay) {
  const auto f = butterworth_lowpass2(fs, fc);
  const double T = 1.0 / fs;
  auto L = [&](double w) {
    const C z = std::polar(1.0, w * T);
    const C h = (f->b0 + f->b1 / z + f->b2 / (z * z)) / (1.0 + f->a1 / z + f->a2 / (z * z));
    return K * T / (z - 1.0) * std::pow(z, -delay) * h;
  };
  // Phase runs from −90° down; find the crossing of −180° (imaginary part changes sign while
  // the real part is negative).
  double lo = 1e-3, hi = kPi / T;
  for (int i = 1; i < 100000; ++i) {
    const double w = i * (kPi / T) / 100000;
    if (L(w).imag() > 0 && L(w).real() < 0) {
      hi = w;
      lo = (i - 1) * (kPi / T) / 100000;
      break;
    }
  }
  for (int it = 0; it < 100; ++it) {
    const double mid = 0.5 * (lo + hi);
    (L(mid).imag() > 0 ? hi : lo) = mid;
  }
  return 1.0 / std::abs(L(0.5 * (lo + hi)));
}

TEST(ForceLoop, BookNumbers) {
  const auto k1 = analyse_force_loop({1.0, 100.0, 2.5, 1});
  ASSERT_TRUE(k1.ok());
  EXPECT_NEAR(k1->gain_margin, 16.9, 0.06);  // §3.3.2: GM = 16.9 at K = 1
  const auto k4 = analyse_force_loop({4.0, 100.0, 2.5, 1});
  ASSERT_TRUE(k4.ok());
  EXPECT_LT(k4->overshoot_pct, 1.0);          // about critically damped at K = 4
  EXPECT_NEAR(k4->bandwidth_hz, 1.3, 0.05);   // footnote 14: 1.3 Hz
  EXPECT_NEAR(k1->critical_gain, 3.7, 0.05);  // dominant pole turns complex just below 4
  const auto k5 = analyse_force_loop({5.0, 100.0, 2.5, 1});
  ASSERT_TRUE(k5.ok());
  EXPECT_NEAR(k5->overshoot_pct, 8.0, 0.1);  // 8 % overshoot at K = 5
}

TEST(ForceLoop, AgreesWithFrequencyResponseAndDirectSimulation) {
  for (double fc : {2.5, 5.0, 10.0}) {
    for (int delay : {0, 1, 2}) {
      const auto r = analyse_force_loop({1.0, 100.0, fc, delay});
      ASSERT_TRUE(r.ok());
      EXPECT_NEAR(r->gain_margin, force_gain_margin(1.0, 100.0, fc, delay), 1e-6)
          << "fc=" << fc << " delay=" << delay;
    }
    for (double K : {3.0, 5.0, 8.0}) {
      const auto r = analyse_force_loop({K, 100.0, fc, 1});
      ASSERT_TRUE(r.ok());
      if (r->stable) {
        EXPECT_NEAR(r->overshoot_pct, force_overshoot(K, 100.0, fc), 1e-6)
            << "fc=" << fc << " K=" << K;
      }
    }
  }
}

TEST(ForceLoop, HigherCutoffAllowsHigherGains) {
  const double gm25 = analyse_force_loop({1.0, 100.0, 2.5, 1})->gain_margin;
  const double gm5 = analyse_force_loop({1.0, 100.0, 5.0, 1})->gain_margin;
  const double gm10 = analyse_force_loop({1.0, 100.0, 10.0, 1})->gain_margin;
  EXPECT_LT(gm25, gm5);
  EXPECT_LT(gm5, gm10);
}

TEST(LoopAnalysis, RejectsInvalidArguments) {
  EXPECT_EQ(analyse_vision_loop({0.0, 25.0, 2}).error(), LoopError::invalid_argument);
  EXPECT_EQ(analyse_vision_loop({1.0, -1.0, 2}).error(), LoopError::invalid_argument);
  EXPECT_EQ(analyse_vision_loop({1.0, 25.0, kMaxLoopDelay + 1}).error(),
            LoopError::invalid_argument);
  EXPECT_EQ(analyse_force_loop({1.0, 100.0, 60.0, 1}).error(), LoopError::invalid_argument);
  EXPECT_EQ(analyse_force_loop({1.0, 100.0, 2.5, -1}).error(), LoopError::invalid_argument);
  EXPECT_EQ(analyse_force_loop({NAN, 100.0, 2.5, 1}).error(), LoopError::invalid_argument);
}

TEST(LoopAnalysis, UnstableGainsReportIt) {
  const auto r = analyse_force_loop({20.0, 100.0, 2.5, 1});
  ASSERT_TRUE(r.ok());
  EXPECT_FALSE(r->stable);
  EXPECT_LT(r->gain_margin, 1.0);
  EXPECT_TRUE(std::isinf(r->overshoot_pct));
}

TEST(LoopAnalysis, DoesNotAllocate) {
  double gm = 0;
  EXPECT_NO_ALLOCATION(gm = analyse_force_loop({4.0, 100.0, 2.5, 1})->gain_margin);
  EXPECT_GT(gm, 1.0);
}

}  // namespace
}  // namespace visforce::tff
