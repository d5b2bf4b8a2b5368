#pragma once
// PGM (Netpbm "P5", binary 8-bit grey) reading and writing for the host tools and tests.
// The header may carry comments ('#' to the end of the line) anywhere between its fields;
// maxval must be 1..255 and samples are rescaled to 0..255 when it is not 255. Malformed input
// throws PgmError with a message that says what is wrong and where.
#include <cstdint>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "vision/image.hpp"

namespace visforce::imageio {

/// Largest width or height accepted (keeps a corrupt header from asking for gigabytes).
inline constexpr int kMaxPgmSide = 16384;

struct PgmError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// An owning 8-bit grey image.
struct GreyImage {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> pixels;  ///< row-major, width·height bytes
  std::string comment;               ///< the header comments, joined by '\n'

  vision::ImageView view() const { return vision::ImageView(pixels.data(), width, height); }
  vision::MutableImageView mutable_view() { return vision::MutableImageView(pixels.data(), width, height); }
};

/// Parses a P5 file held in memory.
GreyImage parse_pgm(std::span<const std::uint8_t> bytes);
/// Reads a P5 file; PgmError also for files that cannot be opened.
GreyImage read_pgm(const std::string& path);

/// Encodes a view as P5 with maxval 255 and an optional comment (one '#' line per line).
std::vector<std::uint8_t> encode_pgm(const vision::ImageView& image, const std::string& comment = "");
/// Writes a view as a P5 file; PgmError when the file cannot be written.
void write_pgm(const std::string& path, const vision::ImageView& image, const std::string& comment = "");

}  // namespace visforce::imageio
