// Image views: windows, centred windows, interlace fields and capacities.
#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

#include "no_allocation.hpp"
#include "vision/image.hpp"

namespace visforce::vision {
namespace {

std::vector<std::uint8_t> ramp(int w, int h) {
  std::vector<std::uint8_t> p(static_cast<std::size_t>(w) * h);
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) p[static_cast<std::size_t>(v) * w + u] = static_cast<std::uint8_t>((u + 7 * v) & 0xff);
  return p;
}

TEST(ImageView, WindowsShareThePixelsAndClip) {
  auto p = ramp(20, 10);
  const ImageView img(p.data(), 20, 10);
  const ImageView w = img.window(3, 2, 5, 4);
  ASSERT_EQ(w.width(), 5);
  ASSERT_EQ(w.height(), 4);
  EXPECT_EQ(w.stride(), 20);
  EXPECT_EQ(w.at(0, 0), img.at(3, 2));
  EXPECT_EQ(w.at(4, 3), img.at(7, 5));
  const ImageView clipped = img.window(15, 8, 10, 10);
  EXPECT_EQ(clipped.width(), 5);
  EXPECT_EQ(clipped.height(), 2);
  EXPECT_EQ(clipped.at(4, 1), img.at(19, 9));
  EXPECT_TRUE(img.window(30, 0, 4, 4).empty());
  const ImageView c = img.centred_window(8, 4);
  EXPECT_EQ(c.at(0, 0), img.at(6, 3));
  const PrincipalPoint pp = PrincipalPoint::centre_of(c);
  EXPECT_DOUBLE_EQ(pp.c_x, 3.5);
  EXPECT_DOUBLE_EQ(pp.c_y, 1.5);
}

TEST(ImageView, FieldHoldsEveryOtherLine) {
  auto p = ramp(8, 7);
  const ImageView img(p.data(), 8, 7);
  const ImageView odd = img.field(0);  // the book's lines 1, 3, 5, 7
  ASSERT_EQ(odd.height(), 4);
  EXPECT_EQ(odd.stride(), 16);
  for (int k = 0; k < 4; ++k) EXPECT_EQ(odd.at(3, k), img.at(3, 2 * k));
  const ImageView even = img.field(1);
  ASSERT_EQ(even.height(), 3);
  for (int k = 0; k < 3; ++k) EXPECT_EQ(even.at(5, k), img.at(5, 2 * k + 1));
  // A window of a field is a field of a window.
  EXPECT_EQ(odd.window(2, 1, 3, 2).at(1, 1), img.at(3, 4));
  EXPECT_TRUE(img.field(7).empty());
}

TEST(ImageBuffer, StaticCapacityAndResize) {
  static GrabBuffer grab;  // 512×512, static storage as on the board
  EXPECT_EQ(grab.width(), kMaxGrabWidth);
  EXPECT_TRUE(grab.resize(256, 256));
  EXPECT_FALSE(grab.resize(513, 10));
  EXPECT_EQ(grab.width(), 256);
  EXPECT_NO_ALLOCATION({
    auto mv = grab.mutable_view();
    mv.fill(17);
    mv.at(255, 255) = 3;
  });
  EXPECT_EQ(grab.view().at(255, 255), 3);
  EXPECT_EQ(grab.view().stride(), kMaxGrabWidth);
  EXPECT_EQ(grab.view().centred_window(kContourImageSide, kContourImageSide).width(), 128);
}

}  // namespace
}  // namespace visforce::vision
