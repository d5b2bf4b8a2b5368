#pragma once
// A fixed-capacity text buffer for console lines, so the board never needs printf (which would
// drag newlib's allocator into the image). Output is truncated, never overflowed.

#include <cstddef>
#include <cstdint>

namespace visforce::board {

template <std::size_t N>
class Text {
 public:
  Text& operator<<(const char* s) {
    while (s && *s) put(*s++);
    return *this;
  }
  Text& operator<<(char c) {
    put(c);
    return *this;
  }
  Text& operator<<(std::uint32_t v) { return unsigned_(v); }
  Text& operator<<(std::int32_t v) {
    if (v < 0) {
      put('-');
      return unsigned_(static_cast<std::uint64_t>(-static_cast<std::int64_t>(v)));
    }
    return unsigned_(static_cast<std::uint64_t>(v));
  }
  Text& operator<<(std::uint64_t v) { return unsigned_(v); }
  Text& operator<<(std::int64_t v) {
    if (v < 0) {
      put('-');
      return unsigned_(static_cast<std::uint64_t>(-(v + 1)) + 1u);
    }
    return unsigned_(static_cast<std::uint64_t>(v));
  }

  const char* c_str() const { return buf_; }
  std::size_t size() const { return len_; }
  void clear() {
    len_ = 0;
    buf_[0] = '\0';
  }

 private:
  void put(char c) {
    if (len_ + 1 < N) {
      buf_[len_++] = c;
      buf_[len_] = '\0';
    }
  }
  Text& unsigned_(std::uint64_t v) {
    char digits[20];
    int n = 0;
    do {
      digits[n++] = static_cast<char>('0' + v % 10u);
      v /= 10u;
    } while (v != 0u);
    while (n > 0) put(digits[--n]);
    return *this;
  }

  char buf_[N] = {};
  std::size_t len_ = 0;
};

}  // namespace visforce::board
