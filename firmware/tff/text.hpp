#pragma once
// Fixed-capacity text output and exact decimal numbers for the task language.
//
// TextSink writes into a caller-owned char buffer and never allocates; when the buffer is full
// it keeps the text NUL-terminated, drops the rest and remembers that it truncated.
//
// Decimal numbers: the task language accepts at most kMaxSignificantDigits significant digits
// and magnitudes 0 or in [1e-8, 1e15). Within that domain parse_decimal() is correctly rounded
// (one exact multiplication or division by an exactly representable power of ten) and
// write_number() prints the same digits back, so printing a parsed program and parsing the
// text again gives bit-identical doubles. (Generic helper; kept in tff/ until core/ has one.)

#include <cstddef>
#include <cstdint>

namespace visforce::tff {

class TextSink {
 public:
  /// `capacity` includes the terminating NUL; a capacity of 0 discards everything.
  TextSink(char* buffer, std::size_t capacity);

  void put(char c);
  void put(const char* text);
  /// Writes `count` bytes of `text` (which need not be NUL-terminated).
  void put(const char* text, std::size_t count);
  void put_int(std::int64_t value);
  /// Shortest decimal with at most 15 significant digits (see file comment); exponent form
  /// ("2.5e-7") below 1e-4 and at or above 1e15; "nan", "inf" and "-inf" for non-finite values.
  void put_number(double value);

  const char* c_str() const { return capacity_ ? buffer_ : ""; }
  std::size_t size() const { return size_; }
  bool truncated() const { return truncated_; }
  void clear();

 private:
  char* buffer_;
  std::size_t capacity_;
  std::size_t size_ = 0;
  bool truncated_ = false;
};

/// A TextSink with its own storage of N bytes (N-1 characters).
template <std::size_t N>
class FixedText : public TextSink {
  static_assert(N > 0, "FixedText needs room for the terminating NUL");

 public:
  FixedText() : TextSink(storage_, N) {}
  FixedText(const FixedText&) = delete;
  FixedText& operator=(const FixedText&) = delete;

 private:
  char storage_[N] = {};
};

/// An ASCII decimal digit (bytes of UTF-8 sequences never are).
inline constexpr bool is_digit(unsigned char c) { return c >= '0' && c <= '9'; }

inline constexpr int kMaxSignificantDigits = 15;
inline constexpr int kMinDecimalExponent = -8;  ///< smallest non-zero magnitude 1e-8
inline constexpr int kMaxDecimalExponent = 14;  ///< magnitudes below 1e15

enum class DecimalError : std::uint8_t {
  ok = 0,
  not_a_number,     ///< no digits where a number was expected
  too_many_digits,  ///< more than kMaxSignificantDigits significant digits
  out_of_range,     ///< non-zero magnitude below 1e-8 or at/above 1e15
};
const char* to_string(DecimalError e);

/// A decimal number as written: (-1)^negative · mantissa · 10^exponent, mantissa without
/// trailing zeros (0 for zero).
struct DecimalParse {
  std::uint64_t mantissa = 0;
  int exponent = 0;
  bool negative = false;
  std::size_t length = 0;  ///< bytes consumed (0 when nothing resembling a number was found)
  DecimalError error = DecimalError::not_a_number;

  /// The value times 10^shift (a unit conversion such as ms → s is shift -3), correctly
  /// rounded. Fails with out_of_range when the shifted magnitude leaves [1e-8, 1e15).
  DecimalError to_double(double& out, int shift = 0) const;
};

/// Parses [+-]digits[.digits][(e|E)[+-]digits] (or [+-].digits...) at the start of `text`
/// (`size` bytes). On error `length` still spans the malformed lexeme so a caller can point at
/// it. error is ok, not_a_number or too_many_digits; the range is checked by to_double().
DecimalParse parse_decimal(const char* text, std::size_t size);

}  // namespace visforce::tff
