#include "pgm.hpp"

#include <cctype>
#include <fstream>
#include <iterator>

namespace visforce::imageio {

namespace {

class HeaderReader {
 public:
  explicit HeaderReader(std::span<const std::uint8_t> b) : b_(b) {}

  // Skips whitespace and comments; collects comment text.
  void skip(std::string& comments) {
    while (pos_ < b_.size()) {
      const auto c = b_[pos_];
      if (c == '#') {
        std::size_t end = pos_ + 1;
        while (end < b_.size() && b_[end] != '\n' && b_[end] != '\r') ++end;
        std::string text(reinterpret_cast<const char*>(b_.data()) + pos_ + 1, end - pos_ - 1);
        if (!text.empty() && text.front() == ' ') text.erase(0, 1);
        if (!comments.empty()) comments += '\n';
        comments += text;
        pos_ = end;
      } else if (std::isspace(c)) {
        ++pos_;
      } else {
        break;
      }
    }
  }

  long number(const char* what, std::string& comments) {
    skip(comments);
    if (pos_ >= b_.size()) throw PgmError(std::string("PGM header ends before the ") + what);
    if (!std::isdigit(b_[pos_])) {
      throw PgmError(std::string("PGM header: expected the ") + what + " at byte " + std::to_string(pos_));
    }
    long v = 0;
    while (pos_ < b_.size() && std::isdigit(b_[pos_])) {
      v = v * 10 + (b_[pos_] - '0');
      if (v > 1000000) throw PgmError(std::string("PGM header: ") + what + " is too large");
      ++pos_;
    }
    return v;
  }

  std::size_t pos() const { return pos_; }
  void advance(std::size_t n) { pos_ += n; }
  bool at_end() const { return pos_ >= b_.size(); }
  std::uint8_t peek() const { return b_[pos_]; }

 private:
  std::span<const std::uint8_t> b_;
  std::size_t pos_ = 0;
};

}  // namespace

GreyImage parse_pgm(std::span<const std::uint8_t> bytes) {
  if (bytes.size() < 2 || bytes[0] != 'P') throw PgmError("not a PGM file (no 'P5' magic number)");
  if (bytes[1] != '5') {
    if (bytes[1] == '2') throw PgmError("ASCII PGM (P2) is not supported; convert to binary P5");
    throw PgmError(std::string("unsupported Netpbm type 'P") + static_cast<char>(bytes[1]) + "' (only P5)");
  }
  HeaderReader h(bytes);
  h.advance(2);
  GreyImage img;
  if (!h.at_end() && !std::isspace(h.peek()) && h.peek() != '#') throw PgmError("PGM: no whitespace after 'P5'");
  const long w = h.number("width", img.comment);
  const long ht = h.number("height", img.comment);
  const long maxval = h.number("maxval", img.comment);
  if (w <= 0 || ht <= 0) throw PgmError("PGM: width and height must be positive");
  if (w > kMaxPgmSide || ht > kMaxPgmSide) {
    throw PgmError("PGM: image larger than " + std::to_string(kMaxPgmSide) + " pixels on a side");
  }
  if (maxval < 1 || maxval > 255) {
    throw PgmError("PGM: maxval " + std::to_string(maxval) + " not supported (8-bit only: 1..255)");
  }
  if (h.at_end() || !std::isspace(h.peek())) throw PgmError("PGM: expected one whitespace byte after maxval");
  h.advance(1);
  const std::size_t need = static_cast<std::size_t>(w) * static_cast<std::size_t>(ht);
  const std::size_t have = bytes.size() - h.pos();
  if (have < need) {
    throw PgmError("PGM: truncated pixel data (" + std::to_string(have) + " of " + std::to_string(need) + " bytes)");
  }
  img.width = static_cast<int>(w);
  img.height = static_cast<int>(ht);
  img.pixels.assign(bytes.begin() + static_cast<std::ptrdiff_t>(h.pos()),
                    bytes.begin() + static_cast<std::ptrdiff_t>(h.pos() + need));
  if (maxval != 255) {
    for (auto& p : img.pixels) {
      if (p > maxval) throw PgmError("PGM: sample larger than maxval");
      p = static_cast<std::uint8_t>((p * 255 + maxval / 2) / maxval);
    }
  }
  return img;
}

GreyImage read_pgm(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw PgmError("cannot open '" + path + "'");
  const std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  try {
    return parse_pgm(bytes);
  } catch (const PgmError& e) {
    throw PgmError(path + ": " + e.what());
  }
}

std::vector<std::uint8_t> encode_pgm(const vision::ImageView& image, const std::string& comment) {
  std::string header = "P5\n";
  std::size_t start = 0;
  while (!comment.empty() && start <= comment.size()) {
    const std::size_t end = comment.find('\n', start);
    header += "# " + comment.substr(start, end == std::string::npos ? std::string::npos : end - start) + "\n";
    if (end == std::string::npos) break;
    start = end + 1;
  }
  header += std::to_string(image.width()) + " " + std::to_string(image.height()) + "\n255\n";
  std::vector<std::uint8_t> out(header.begin(), header.end());
  for (int v = 0; v < image.height(); ++v) out.insert(out.end(), image.row(v), image.row(v) + image.width());
  return out;
}

void write_pgm(const std::string& path, const vision::ImageView& image, const std::string& comment) {
  const auto bytes = encode_pgm(image, comment);
  std::ofstream out(path, std::ios::binary);
  if (!out) throw PgmError("cannot write '" + path + "'");
  out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  if (!out) throw PgmError("error writing '" + path + "'");
}

}  // namespace visforce::imageio
