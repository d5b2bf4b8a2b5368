#pragma once
// Errors are values in the core: a Status names what went wrong in words a person can read,
// and Result<T> carries either a value or a Status. Modules with richer failure modes define
// their own enum (e.g. the SCHUNK driver's) and use Result<T, TheirEnum>.

#include <cstdint>
#include <type_traits>
#include <utility>

namespace visforce {

enum class Status : std::uint8_t {
  ok = 0,
  invalid_argument,  ///< an input is outside its documented domain
  ill_conditioned,   ///< a solve would divide by (nearly) zero
  singular,          ///< a matrix or configuration is singular
  out_of_range,      ///< a value exceeds a limit
  capacity_exceeded, ///< a fixed-capacity container is full
  not_ready,         ///< no data yet
  stale,             ///< data exists but is older than allowed
  timeout,           ///< a deadline passed
  not_found,         ///< a search found nothing
  io_error,          ///< the HAL reported a failure
};

/// Human-readable name of a Status ("ill_conditioned", ...). Never returns null.
const char* to_string(Status s);

template <class T, class E = Status>
class [[nodiscard]] Result {
  static_assert(std::is_enum_v<E>, "Result error type must be an enum");

 public:
  // NOLINTNEXTLINE(google-explicit-constructor): a value converts to a successful Result.
  constexpr Result(const T& value) : value_(value), error_(E{}), has_value_(true) {}
  // NOLINTNEXTLINE(google-explicit-constructor): an error converts to a failed Result.
  constexpr Result(E error) : value_(), error_(error), has_value_(false) {}

  constexpr bool ok() const { return has_value_; }
  constexpr explicit operator bool() const { return has_value_; }
  constexpr E error() const { return has_value_ ? E{} : error_; }

  /// The value; only meaningful when ok(). Callers check ok() first.
  constexpr const T& value() const { return value_; }
  constexpr T& value() { return value_; }
  constexpr const T& operator*() const { return value_; }
  constexpr const T* operator->() const { return &value_; }
  constexpr T value_or(const T& fallback) const { return has_value_ ? value_ : fallback; }

 private:
  T value_;
  E error_;
  bool has_value_;
};

}  // namespace visforce
