#include "sensors/grey_noise.hpp"

#include <cmath>
#include <cstring>

namespace visforce::emu {

GreyNoise::GreyNoise(double sigma, std::uint64_t seed_value)
    : sigma_(sigma), quantile_(4096), tables_(static_cast<std::size_t>(kTables) * 4096u) {
  // Inverse normal CDF by Newton on erfc (done once).
  for (std::size_t i = 0; i < quantile_.size(); ++i) {
    const double p = (static_cast<double>(i) + 0.5) / static_cast<double>(quantile_.size());
    double x = 0.0;
    for (int it = 0; it < 100; ++it) {
      const double cdf = 0.5 * std::erfc(-x / std::sqrt(2.0));
      const double pdf = std::exp(-0.5 * x * x) / std::sqrt(2.0 * 3.141592653589793);
      const double dx = (cdf - p) / pdf;
      x -= dx;
      if (std::abs(dx) < 1e-14) break;
    }
    quantile_[i] = static_cast<float>(x);
  }
  seed(seed_value);
}

void GreyNoise::seed(std::uint64_t s) {
  bits_left_ = 0;
  rng_.reseed(s);
}

const std::uint8_t* GreyNoise::table_for(double grey) {
  for (int i = 0; i < tables_used_; ++i) {
    if (table_grey_[static_cast<std::size_t>(i)] == grey) return &tables_[static_cast<std::size_t>(i) * 4096u];
  }
  int slot;
  if (tables_used_ < kTables) {
    slot = tables_used_++;
  } else {
    slot = next_evict_;
    next_evict_ = (next_evict_ + 1) % kTables;
  }
  table_grey_[static_cast<std::size_t>(slot)] = grey;
  std::uint8_t* t = &tables_[static_cast<std::size_t>(slot) * 4096u];
  for (std::size_t i = 0; i < 4096u; ++i) {
    // The same arithmetic as draw().
    t[i] = quantise(sigma_ > 0.0 ? grey + sigma_ * static_cast<double>(quantile_[i]) : grey);
  }
  return t;
}

void GreyNoise::fill(std::uint8_t* px, int n, const std::uint8_t* table) {
  if (!(sigma_ > 0.0)) {
    if (n > 0) std::memset(px, table[0], static_cast<std::size_t>(n));
    return;
  }
  // Draws left in the current number, then whole numbers of five, then a fresh number.
  std::uint64_t bits = bits_;
  int left = bits_left_;
  for (; n > 0 && left > 0; --n, --left) {
    *px++ = table[bits & 0xFFFu];
    bits >>= 12;
  }
  if (n >= 5) {
    Xoshiro256 r = rng_;  // a local copy: its state stays in registers for the loop
    for (; n >= 5; n -= 5, px += 5) {
      const std::uint64_t b = r.next();
      px[0] = table[b & 0xFFFu];
      px[1] = table[(b >> 12) & 0xFFFu];
      px[2] = table[(b >> 24) & 0xFFFu];
      px[3] = table[(b >> 36) & 0xFFFu];
      px[4] = table[(b >> 48) & 0xFFFu];
    }
    rng_ = r;
  }
  if (n > 0) {
    bits = rng_.next();
    left = 5;
    for (; n > 0; --n, --left) {
      *px++ = table[bits & 0xFFFu];
      bits >>= 12;
    }
  }
  bits_ = bits;
  bits_left_ = left;
}

}  // namespace visforce::emu
