#include "tff/text.hpp"

#include <cmath>

namespace visforce::tff {

namespace {

// 10^0 .. 10^22 are exactly representable in binary64.
constexpr double kPow10[] = {1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,  1e8,  1e9,  1e10, 1e11,
                             1e12, 1e13, 1e14, 1e15, 1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22};
constexpr int kMaxExactPow10 = 22;

double scale_pow10(double x, int e) {
  // Exact power when |e| <= 22; otherwise in steps (only reached for values outside the
  // language's range, where a last-digit error is acceptable).
  while (e > kMaxExactPow10) {
    x *= kPow10[kMaxExactPow10];
    e -= kMaxExactPow10;
  }
  while (e < -kMaxExactPow10) {
    x /= kPow10[kMaxExactPow10];
    e += kMaxExactPow10;
  }
  return e >= 0 ? x * kPow10[e] : x / kPow10[-e];
}

}  // namespace

const char* to_string(DecimalError e) {
  switch (e) {
    case DecimalError::ok: return "ok";
    case DecimalError::not_a_number: return "not_a_number";
    case DecimalError::too_many_digits: return "too_many_digits";
    case DecimalError::out_of_range: return "out_of_range";
  }
  return "unknown";
}

TextSink::TextSink(char* buffer, std::size_t capacity) : buffer_(buffer), capacity_(capacity) {
  if (capacity_) buffer_[0] = '\0';
}

void TextSink::clear() {
  size_ = 0;
  truncated_ = false;
  if (capacity_) buffer_[0] = '\0';
}

void TextSink::put(char c) {
  if (size_ + 1 >= capacity_) {
    truncated_ = true;
    return;
  }
  buffer_[size_++] = c;
  buffer_[size_] = '\0';
}

void TextSink::put(const char* text) {
  if (!text) return;
  while (*text) put(*text++);
}

void TextSink::put(const char* text, std::size_t count) {
  for (std::size_t i = 0; i < count; ++i) put(text[i]);
}

void TextSink::put_int(std::int64_t value) {
  char digits[24];
  int n = 0;
  // Work with the negative value so that INT64_MIN is representable.
  std::int64_t v = value < 0 ? value : -value;
  do {
    digits[n++] = static_cast<char>('0' - (v % 10));
    v /= 10;
  } while (v != 0);
  if (value < 0) put('-');
  while (n > 0) put(digits[--n]);
}

void TextSink::put_number(double value) {
  if (std::isnan(value)) {
    put("nan");
    return;
  }
  if (std::isinf(value)) {
    put(value < 0 ? "-inf" : "inf");
    return;
  }
  if (value == 0.0) {
    put('0');
    return;
  }
  if (value < 0) put('-');
  const double a = std::fabs(value);
  // Decimal exponent of the leading digit, then the 15 significant digits as an integer.
  int e10 = static_cast<int>(std::floor(std::log10(a)));
  constexpr double kLow = 1e14, kHigh = 1e15;
  double scaled = std::nearbyint(scale_pow10(a, kMaxSignificantDigits - 1 - e10));
  if (scaled >= kHigh) {
    ++e10;
    scaled = std::nearbyint(scale_pow10(a, kMaxSignificantDigits - 1 - e10));
  } else if (scaled < kLow) {
    --e10;
    scaled = std::nearbyint(scale_pow10(a, kMaxSignificantDigits - 1 - e10));
  }
  if (scaled >= kHigh) {  // rounding carried into a 16th digit (e.g. 9.999...): renormalise
    ++e10;
    scaled = kLow;
  }
  auto m = static_cast<std::uint64_t>(scaled);
  char digits[kMaxSignificantDigits];
  for (int i = kMaxSignificantDigits - 1; i >= 0; --i) {
    digits[i] = static_cast<char>('0' + m % 10);
    m /= 10;
  }
  int nd = kMaxSignificantDigits;
  while (nd > 1 && digits[nd - 1] == '0') --nd;

  if (e10 < -4 || e10 > kMaxDecimalExponent) {
    put(digits[0]);
    if (nd > 1) {
      put('.');
      put(digits + 1, static_cast<std::size_t>(nd - 1));
    }
    put('e');
    put_int(e10);
    return;
  }
  if (e10 < 0) {
    put("0.");
    for (int i = 0; i < -e10 - 1; ++i) put('0');
    put(digits, static_cast<std::size_t>(nd));
    return;
  }
  // e10 + 1 digits before the point.
  for (int i = 0; i <= e10; ++i) put(i < nd ? digits[i] : '0');
  if (nd > e10 + 1) {
    put('.');
    put(digits + e10 + 1, static_cast<std::size_t>(nd - e10 - 1));
  }
}

DecimalParse parse_decimal(const char* text, std::size_t size) {
  DecimalParse r;
  std::size_t i = 0;
  bool negative = false;
  if (i < size && (text[i] == '+' || text[i] == '-')) {
    negative = text[i] == '-';
    ++i;
  }
  std::uint64_t mantissa = 0;
  int significant = 0;  // digits accumulated into the mantissa (after leading zeros)
  int dropped = 0;      // digits beyond the limit
  int exponent = 0;     // decimal exponent to apply to the mantissa
  bool any_digit = false;
  bool nonzero_dropped = false;
  auto take = [&](char c, bool fractional) {
    any_digit = true;
    const int d = c - '0';
    if (significant == 0 && d == 0) {
      if (fractional) --exponent;
      return;
    }
    if (significant < kMaxSignificantDigits) {
      mantissa = mantissa * 10 + static_cast<std::uint64_t>(d);
      ++significant;
      if (fractional) --exponent;
    } else {
      ++dropped;
      if (d != 0) nonzero_dropped = true;
      if (!fractional) ++exponent;
    }
  };
  while (i < size && is_digit(text[i])) take(text[i++], false);
  if (i < size && text[i] == '.' && (any_digit || (i + 1 < size && is_digit(text[i + 1])))) {
    ++i;
    while (i < size && is_digit(text[i])) take(text[i++], true);
  }
  if (!any_digit) {
    r.length = 0;
    r.error = DecimalError::not_a_number;
    return r;
  }
  if (i < size && (text[i] == 'e' || text[i] == 'E')) {
    std::size_t j = i + 1;
    bool eneg = false;
    if (j < size && (text[j] == '+' || text[j] == '-')) {
      eneg = text[j] == '-';
      ++j;
    }
    if (j < size && is_digit(text[j])) {
      int e = 0;
      while (j < size && is_digit(text[j])) {
        if (e < 10000) e = e * 10 + (text[j] - '0');
        ++j;
      }
      exponent += eneg ? -e : e;
      i = j;
    }
  }
  r.length = i;
  // Zeros beyond the digit limit are harmless (1000000000000000000 has one significant digit);
  // other dropped digits are an error.
  if (dropped > 0 && nonzero_dropped) {
    r.error = DecimalError::too_many_digits;
    return r;
  }
  if (mantissa == 0) {
    r.exponent = 0;
    r.negative = false;  // -0 is normalised to 0
    r.error = DecimalError::ok;
    return r;
  }
  while (mantissa % 10 == 0) {
    mantissa /= 10;
    ++exponent;
  }
  r.mantissa = mantissa;
  r.exponent = exponent;
  r.negative = negative;
  r.error = DecimalError::ok;
  return r;
}

DecimalError DecimalParse::to_double(double& out, int shift) const {
  if (error != DecimalError::ok) return error;
  if (mantissa == 0) {
    out = 0.0;
    return DecimalError::ok;
  }
  int digits = 0;
  for (std::uint64_t m = mantissa; m != 0; m /= 10) ++digits;
  const int e = exponent + shift;
  const int magnitude = digits - 1 + e;  // decimal exponent of the leading digit
  if (magnitude < kMinDecimalExponent || magnitude > kMaxDecimalExponent) {
    return DecimalError::out_of_range;
  }
  // mantissa < 10^15 < 2^53 is exact and |e| <= 22 here: one correctly rounded operation.
  const double m = static_cast<double>(mantissa);
  const double v = e >= 0 ? m * kPow10[e] : m / kPow10[-e];
  out = negative ? -v : v;
  return DecimalError::ok;
}

}  // namespace visforce::tff
