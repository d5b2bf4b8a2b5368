// Statistics of the F/T noise model: peak to peak, spikes, quantisation, determinism.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "no_allocation.hpp"
#include "sensors/ft_noise.hpp"

namespace visforce::emu {
namespace {

TEST(FtNoise, BookProfilePeakToPeakSpikesAndTorqueScale) {
  FtNoise n(FtNoiseProfile::book(), 42);
  const int per_s = 100;  // the force loop's rate
  const int seconds = 2000;
  std::vector<double> pp;
  int spikes = 0;
  double peak = 0, m2_torque = 0, m2_force = 0;
  bool in_spike = false;
  for (int s = 0; s < seconds; ++s) {
    double lo = 1e9, hi = -1e9;
    for (int k = 0; k < per_s; ++k) {
      const Wrench w = n.sample(TimeUs(s) * 1000000 + TimeUs(k) * 10000);
      lo = std::min(lo, w(0));
      hi = std::max(hi, w(0));
      peak = std::max(peak, std::abs(w(0)));
      const bool big = std::abs(w(0)) > 4.0;  // > 5.7 σ of the broadband part
      if (big && !in_spike) ++spikes;
      in_spike = big;
      m2_force += w(1) * w(1);
      m2_torque += w(4) * w(4);
    }
    pp.push_back(hi - lo);
  }
  std::nth_element(pp.begin(), pp.begin() + pp.size() / 2, pp.end());
  const double median_pp = pp[pp.size() / 2];
  EXPECT_GT(median_pp, 3.0);  // "about 3.5 N" over a second of unfiltered data
  EXPECT_LT(median_pp, 4.5);
  // 0.2 spikes/s (amplitudes 4..8 N on top of the broadband noise): 400 ± 4σ_Poisson.
  EXPECT_NEAR(spikes, 400, 80);
  EXPECT_LT(peak, 11.0);  // peaks up to about 10 N
  EXPECT_GT(peak, 8.0);
  EXPECT_NEAR(std::sqrt(m2_torque / m2_force), 100.0, 5.0);
}

TEST(FtNoise, QuantisationStep) {
  FtNoise n;
  const Wrench q = n.quantise((Wrench() << 1.0, -0.2, 30.17, 100.0, -17.0, 52.6).finished());
  const double r = 0.35;
  EXPECT_NEAR(q(0), 3 * r, 1e-12);
  EXPECT_NEAR(q(1), -1 * r, 1e-12);
  EXPECT_NEAR(q(2), 86 * r, 1e-12);
  EXPECT_NEAR(q(3), 105.0, 1e-12);
  EXPECT_NEAR(q(4), -0.0, 1e-12);
  EXPECT_NEAR(q(5), 70.0, 1e-12);
  for (int k = 0; k < 100; ++k) {
    const Wrench w = n.quantise(n.sample(k * 10000) + Wrench::Constant(30.0));
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(std::remainder(w(i), r), 0.0, 1e-9);
  }
}

TEST(FtNoise, DeterministicForASeedAndRateIndependent) {
  FtNoise a(FtNoiseProfile::book(), 5), b(FtNoiseProfile::book(), 5), c(FtNoiseProfile::book(), 6);
  bool differs = false;
  for (int k = 0; k < 100; ++k) {
    const Wrench wa = a.sample(k * 10000), wb = b.sample(k * 10000), wc = c.sample(k * 10000);
    EXPECT_EQ(wa, wb);
    differs = differs || wa != wc;
  }
  EXPECT_TRUE(differs);
  // The broadband σ is the same sampled at 1 kHz or at 100 Hz.
  FtNoiseProfile p = FtNoiseProfile::book();
  p.spike_rate_hz = 0;
  FtNoise fast(p, 1), slow(p, 2);
  double m_fast = 0, m_slow = 0;
  const int n = 200000;
  for (int k = 0; k < n; ++k) {
    m_fast += std::pow(fast.sample(TimeUs(k) * 1000)(2), 2);
    m_slow += std::pow(slow.sample(TimeUs(k) * 10000)(2), 2);
  }
  EXPECT_NEAR(std::sqrt(m_fast / n), 0.7, 0.01);
  EXPECT_NEAR(std::sqrt(m_slow / n), 0.7, 0.01);
}

TEST(FtNoise, DigitalProfileIsCleanAndSampleDoesNotAllocate) {
  FtNoise n(FtNoiseProfile::digital(), 3);
  double m2 = 0, peak = 0;
  EXPECT_NO_ALLOCATION({
    for (int k = 0; k < 100000; ++k) {
      const Wrench w = n.sample(TimeUs(k) * 10000);
      m2 += w(0) * w(0);
      peak = std::max(peak, std::abs(w(0)));
    }
  });
  EXPECT_NEAR(std::sqrt(m2 / 100000), 0.2, 0.005);
  EXPECT_LT(peak, 1.2);  // no spikes: < 6σ
}

}  // namespace
}  // namespace visforce::emu
