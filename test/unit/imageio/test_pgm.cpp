// PGM (P5) reading and writing: round trips, comments, maxval scaling, malformed files.
#include <gtest/gtest.h>

#include <cstdio>
#include <string>

#include "pgm.hpp"

namespace visforce::imageio {
namespace {

std::vector<std::uint8_t> bytes(const std::string& s) { return {s.begin(), s.end()}; }

TEST(Pgm, RoundTripWithComment) {
  GreyImage img;
  img.width = 5;
  img.height = 3;
  for (int i = 0; i < 15; ++i) img.pixels.push_back(static_cast<std::uint8_t>(i * 17));
  const auto enc = encode_pgm(img.view(), "made by a test\nsecond line");
  const GreyImage back = parse_pgm(enc);
  EXPECT_EQ(back.width, 5);
  EXPECT_EQ(back.height, 3);
  EXPECT_EQ(back.pixels, img.pixels);
  EXPECT_EQ(back.comment, "made by a test\nsecond line");
  const std::string path = testing::TempDir() + "/vf_pgm_roundtrip.pgm";
  write_pgm(path, img.view());
  EXPECT_EQ(read_pgm(path).pixels, img.pixels);
  std::remove(path.c_str());
}

TEST(Pgm, CommentsBetweenFieldsAndSubWindowViews) {
  auto b = bytes("P5 # magic\n# whole line\n3 # w\n2\n# before maxval\n255\n");
  for (int i = 0; i < 6; ++i) b.push_back(static_cast<std::uint8_t>(10 + i));
  const GreyImage img = parse_pgm(b);
  EXPECT_EQ(img.width, 3);
  EXPECT_EQ(img.view().at(2, 1), 15);
  EXPECT_NE(img.comment.find("before maxval"), std::string::npos);
  // Encoding a window writes only its pixels.
  const auto enc = encode_pgm(img.view().window(1, 0, 2, 2));
  const GreyImage w = parse_pgm(enc);
  EXPECT_EQ(w.pixels, (std::vector<std::uint8_t>{11, 12, 14, 15}));
}

TEST(Pgm, SmallMaxvalIsRescaled) {
  auto b = bytes("P5\n2 1\n15\n");
  b.push_back(0);
  b.push_back(15);
  const GreyImage img = parse_pgm(b);
  EXPECT_EQ(img.pixels[0], 0);
  EXPECT_EQ(img.pixels[1], 255);
}

TEST(Pgm, MalformedFilesGiveClearErrors) {
  auto expect_error = [](const std::string& data, const std::string& fragment) {
    try {
      parse_pgm(bytes(data));
      ADD_FAILURE() << "accepted: " << data;
    } catch (const PgmError& e) {
      EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
    }
  };
  expect_error("", "not a PGM");
  expect_error("P6\n1 1\n255\nabc", "P6");
  expect_error("P2\n1 1\n255\n7\n", "ASCII");
  expect_error("P5\n", "ends before the width");
  expect_error("P5\nx 1\n255\n", "expected the width");
  expect_error("P5\n0 1\n255\n", "positive");
  expect_error("P5\n4 4\n65535\n", "maxval");
  expect_error("P5\n4 4\n255\nab", "truncated");
  expect_error("P5\n99999 99999\n255\n", "larger than");
  expect_error("P5\n2 1\n255", "whitespace");
  expect_error("P5\n1 1\n3\n\x09", "larger than maxval");
  EXPECT_THROW(read_pgm("/nonexistent/dir/file.pgm"), PgmError);
}

}  // namespace
}  // namespace visforce::imageio
