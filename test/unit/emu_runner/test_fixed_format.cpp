// The recorder's number writer against std::to_chars(fixed): the CSV logs must keep exactly the
// text they had (random magnitudes, exact binary ties, decimal near-ties, signed zeros, tiny and
// subnormal values, every precision the logs use and more).
#include <gtest/gtest.h>

#include <charconv>
#include <cmath>
#include <cstring>
#include <random>
#include <string>

#include "runner/recorder.hpp"

namespace visforce::emu {
namespace {

std::string reference(double v, int precision) {
  char buf[400];
  const auto r = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::fixed, precision);
  return std::string(buf, r.ptr);
}

std::string fast(double v, int precision) {
  char buf[400];
  return std::string(buf, write_fixed(buf, v, precision));
}

TEST(FixedFormat, SameTextAsToChars) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> sign(-1.0, 1.0), expo(-12.0, 9.5);
  long checked = 0;
  for (int prec = 0; prec <= 9; ++prec) {
    const double ulp_dec = std::pow(10.0, -(prec + 1));
    for (int i = 0; i < 40000; ++i) {
      const double random = sign(rng) * std::pow(10.0, expo(rng));
      const double tie = static_cast<double>(static_cast<long>(rng() % 2000001) - 1000000) /
                         static_cast<double>(1ull << (rng() % 12));
      const double dec = static_cast<double>(static_cast<long>(rng() % 20000001) - 10000000) * ulp_dec + 5.0 * ulp_dec;
      for (double v : {random, tie, dec, std::nextafter(dec, 1e300), std::nextafter(dec, -1e300)}) {
        ASSERT_EQ(fast(v, prec), reference(v, prec)) << v << " precision " << prec;
        ++checked;
      }
    }
    for (double v : {0.0, -0.0, 1e-320, -1e-320, 5e-324, 0.5, 1.5, 2.5, -0.5, -2.5, 0.125, 0.375, -0.0001, 4e-300,
                     999999999.5, -999999999.4, 1e9, -1e9, 3e15, -4.5e40}) {
      ASSERT_EQ(fast(v, prec), reference(v, prec)) << v << " precision " << prec;
    }
  }
  EXPECT_GT(checked, 1000000);
}

}  // namespace
}  // namespace visforce::emu
