#pragma once
// The camera's grey-level noise (docs/emulator.md, "Rendering"): Gaussian of σ grey levels from
// a seeded xoshiro256** stream, five 12-bit draws per 64-bit number, each mapped through a table
// of standard normal quantiles at (i + ½)/4096; the noisy value is clipped to 0..255 and rounded.
// For a pixel of a known grey the whole mapping (draw → 8-bit output) is one 4096-entry lookup
// table, so that uniform areas cost a table look-up per pixel; the draws and their order are the
// same as pixel by pixel. Allocates only in the constructor.

#include <array>
#include <cstdint>
#include <vector>

#include "plant/random.hpp"

namespace visforce::emu {

class GreyNoise {
 public:
  GreyNoise(double sigma, std::uint64_t seed);
  void seed(std::uint64_t s);
  double sigma() const { return sigma_; }

  /// One pixel of noise-free grey `grey`: the next draw added, clipped, rounded.
  std::uint8_t draw(double grey) {
    if (sigma_ > 0.0) grey += sigma_ * static_cast<double>(quantile_[next_draw()]);
    return quantise(grey);
  }
  /// The output for every draw at noise-free grey `grey` (cached for a few greys).
  const std::uint8_t* table_for(double grey);
  /// n pixels of one grey whose table is `table`: the same as n calls of draw().
  void fill(std::uint8_t* px, int n, const std::uint8_t* table);

 private:
  static std::uint8_t quantise(double grey) {
    grey = grey < 0.0 ? 0.0 : (grey > 255.0 ? 255.0 : grey);
    return static_cast<std::uint8_t>(static_cast<int>(grey + 0.5));
  }
  unsigned next_draw() {
    if (bits_left_ == 0) {
      bits_ = rng_.next();
      bits_left_ = 5;
    }
    const unsigned d = static_cast<unsigned>(bits_ & 0xFFFu);
    bits_ >>= 12;
    --bits_left_;
    return d;
  }

  static constexpr int kTables = 8;
  double sigma_;
  Xoshiro256 rng_;  ///< copied into a local for the fill loop (kept in registers)
  std::vector<float> quantile_;  // 4096 standard normal quantiles
  std::uint64_t bits_ = 0;
  int bits_left_ = 0;
  std::vector<std::uint8_t> tables_;  // kTables × 4096
  std::array<double, kTables> table_grey_{};
  int tables_used_ = 0, next_evict_ = 0;
};

}  // namespace visforce::emu
