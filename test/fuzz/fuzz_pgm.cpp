// Fuzz target for the PGM reader: any input either parses into a consistent image or throws
// PgmError; nothing else (no crash, no other exception, no out-of-bounds read). A parsed image
// must survive the encoder: width, height, pixels and comment come back equal.
// fuzz-deps: visforce_pgm
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <span>

#include "pgm.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    const auto img = visforce::imageio::parse_pgm(std::span<const std::uint8_t>(data, size));
    if (img.width <= 0 || img.height <= 0 ||
        img.pixels.size() != static_cast<std::size_t>(img.width) * static_cast<std::size_t>(img.height)) {
      std::abort();
    }
    // Round trip through the encoder must reproduce the image.
    const auto encoded = visforce::imageio::encode_pgm(img.view(), img.comment);
    const auto again = visforce::imageio::parse_pgm(encoded);
    if (again.width != img.width || again.height != img.height || again.pixels != img.pixels ||
        again.comment != img.comment) {
      std::abort();
    }
  } catch (const visforce::imageio::PgmError&) {
  }
  return 0;
}
