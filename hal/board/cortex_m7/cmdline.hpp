#pragma once
// Words of the semihosting command line (QEMU's -append): "key=value" arguments and flags, for
// the test images (test/target/semihosting_echo.cpp, test/target/pil_firmware.cpp).

#include <cstddef>

namespace visforce::board {

/// What follows `prefix` in the first space-separated word that starts with it, or null.
inline const char* cmdline_after(const char* cmdline, const char* prefix) {
  for (const char* s = cmdline; *s; ++s) {
    if (s != cmdline && s[-1] != ' ') continue;
    const char* a = s;
    const char* k = prefix;
    while (*k && *a == *k) {
      ++a;
      ++k;
    }
    if (*k == '\0') return a;
  }
  return nullptr;
}

/// Copies the value of `key` (up to the next space) into `out`; false when absent or empty.
inline bool cmdline_argument(const char* cmdline, const char* key, char* out, std::size_t capacity) {
  const char* a = cmdline_after(cmdline, key);
  if (a == nullptr || capacity == 0) return false;
  std::size_t n = 0;
  while (*a && *a != ' ' && n + 1 < capacity) out[n++] = *a++;
  out[n] = '\0';
  return n > 0;
}

/// True when `word` is a whole word of the command line.
inline bool cmdline_has_word(const char* cmdline, const char* word) {
  const char* a = cmdline_after(cmdline, word);
  return a != nullptr && (*a == '\0' || *a == ' ');
}

}  // namespace visforce::board
