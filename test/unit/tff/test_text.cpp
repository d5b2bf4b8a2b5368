// Exact decimals of the task language: parse_decimal against strtod, put_number against
// printf("%.15g"), and the round trip parse → print → parse on random decimals.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>

#include "no_allocation.hpp"
#include "tff/text.hpp"

namespace visforce::tff {
namespace {

double parse(const std::string& s, DecimalError* err = nullptr, int shift = 0) {
  const DecimalParse d = parse_decimal(s.data(), s.size());
  double v = NAN;
  const DecimalError e = d.error != DecimalError::ok ? d.error : d.to_double(v, shift);
  if (err) *err = e;
  return v;
}

std::string print(double v) {
  FixedText<64> t;
  t.put_number(v);
  return t.c_str();
}

TEST(Decimal, ParsesLikeStrtodWithinTheLanguageDomain) {
  for (const char* s : {"0", "25", "-0.1", "0.09", "2.5e-7", "1e-8", "-15", ".5", "+3.25",
                        "123456789012345", "0.000123456789012345", "99999999999999.9", "1E3",
                        "550", "0.075", "1.5e2", "7.725"}) {
    DecimalError e;
    const double v = parse(s, &e);
    EXPECT_EQ(e, DecimalError::ok) << s;
    EXPECT_EQ(v, std::strtod(s, nullptr)) << s;  // correctly rounded, like glibc
  }
}

TEST(Decimal, ReportsLengthAndErrors) {
  const std::string text = "-0.5 rad";
  const DecimalParse d = parse_decimal(text.data(), text.size());
  EXPECT_EQ(d.length, 4u);
  EXPECT_EQ(d.mantissa, 5u);
  EXPECT_EQ(d.exponent, -1);
  EXPECT_TRUE(d.negative);
  DecimalError e;
  parse("1.0000000000000001", &e);
  EXPECT_EQ(e, DecimalError::too_many_digits);
  parse("1.000000000000000000", &e);  // trailing zeros are not significant
  EXPECT_EQ(e, DecimalError::ok);
  parse("1e15", &e);
  EXPECT_EQ(e, DecimalError::out_of_range);
  parse("1e-9", &e);
  EXPECT_EQ(e, DecimalError::out_of_range);
  parse("1e-99999999999", &e);
  EXPECT_EQ(e, DecimalError::out_of_range);
  parse("abc", &e);
  EXPECT_EQ(e, DecimalError::not_a_number);
  EXPECT_EQ(parse("-0"), 0.0);
  EXPECT_FALSE(std::signbit(parse("-0")));
}

TEST(Decimal, ShiftConvertsUnitsExactly) {
  EXPECT_EQ(parse("1500", nullptr, -3), 1.5);
  EXPECT_EQ(parse("0.1", nullptr, -3), std::strtod("0.0001", nullptr));
  EXPECT_EQ(parse("1", nullptr, -3), std::strtod("0.001", nullptr));
}

TEST(Decimal, PrintsShortestDigits) {
  EXPECT_EQ(print(0.0), "0");
  EXPECT_EQ(print(-0.0), "0");
  EXPECT_EQ(print(25.0), "25");
  EXPECT_EQ(print(-0.1), "-0.1");
  EXPECT_EQ(print(0.09), "0.09");
  EXPECT_EQ(print(2.5e-7), "2.5e-7");
  EXPECT_EQ(print(1e-4), "0.0001");
  EXPECT_EQ(print(123456789012345.0), "123456789012345");
  EXPECT_EQ(print(1e15), "1e15");
  EXPECT_EQ(print(0.1 + 0.2), "0.3");  // 15 significant digits
  EXPECT_EQ(print(NAN), "nan");
  EXPECT_EQ(print(-INFINITY), "-inf");
}

TEST(Decimal, PrintOfArbitraryDoublesIsWithinTheLastDigit) {
  // Doubles that did not come from a short decimal print to 15 digits that may differ from a
  // correctly rounded "%.15g" in the last digit: within 1e-14 relative.
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> mant(1.0, 10.0);
  std::uniform_int_distribution<int> ex(-8, 14);
  int same = 0;
  for (int i = 0; i < 20000; ++i) {
    const double v = mant(rng) * std::pow(10.0, ex(rng)) * (i % 2 ? -1 : 1);
    char ref[64];
    std::snprintf(ref, sizeof ref, "%.15g", v);
    const double back = parse(print(v));
    EXPECT_NEAR(back, v, 1e-14 * std::fabs(v)) << ref << " vs " << print(v);
    if (back == std::strtod(ref, nullptr)) ++same;
  }
  EXPECT_GT(same, 19000);
}

TEST(Decimal, RoundTripOfRandomDecimalsIsExact) {
  std::mt19937_64 rng(7);
  std::uniform_int_distribution<int> digits(1, 15);
  std::uniform_int_distribution<int> point(-9, 16);
  std::uniform_int_distribution<int> digit(0, 9);
  int checked = 0;
  for (int i = 0; i < 50000; ++i) {
    std::string s = (i % 3 == 0) ? "-" : "";
    const int n = digits(rng);
    std::string ds;
    for (int k = 0; k < n; ++k) ds += static_cast<char>('0' + digit(rng));
    const int p = point(rng);
    std::string text;
    if (p <= 0) {
      text = "0." + std::string(-p, '0') + ds;
    } else if (p >= n) {
      text = ds + std::string(p - n, '0');
    } else {
      text = ds.substr(0, p) + "." + ds.substr(p);
    }
    DecimalError e;
    const double v = parse(s + text, &e);
    if (e != DecimalError::ok) continue;
    ++checked;
    const std::string printed = print(v);
    DecimalError e2;
    EXPECT_EQ(parse(printed, &e2), v) << s + text << " -> " << printed;
    EXPECT_EQ(e2, DecimalError::ok);
    EXPECT_EQ(v, std::strtod((s + text).c_str(), nullptr)) << s + text;
  }
  EXPECT_GT(checked, 30000);
}

TEST(TextSink, TruncatesAndStaysTerminated) {
  FixedText<8> t;
  t.put("abcdef");
  t.put_int(-1234);
  EXPECT_TRUE(t.truncated());
  EXPECT_STREQ(t.c_str(), "abcdef-");
  EXPECT_EQ(t.size(), 7u);
  t.clear();
  EXPECT_FALSE(t.truncated());
  t.put_int(INT64_MIN);
  EXPECT_TRUE(t.truncated());
  TextSink none(nullptr, 0);
  none.put("x");
  EXPECT_STREQ(none.c_str(), "");
  EXPECT_NO_ALLOCATION(FixedText<32> u; u.put_number(3.25); u.put_int(7));
}

}  // namespace
}  // namespace visforce::tff
