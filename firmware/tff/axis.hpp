#pragma once
// The six directions of the task frame: three axial (x, y, z: translations, mm, N) and three
// polar (θx, θy, θz: rotations about those axes, rad, N·mm). The index of an Axis is its row
// in a Twist or Wrench (the book's eqs. A.7 and A.13).

#include <cstdint>

namespace visforce::tff {

enum class Axis : std::uint8_t { x = 0, y, z, thx, thy, thz };

inline constexpr int kAxisCount = 6;
inline constexpr Axis kAllAxes[kAxisCount] = {Axis::x,   Axis::y,   Axis::z,
                                              Axis::thx, Axis::thy, Axis::thz};

constexpr int index(Axis a) { return static_cast<int>(a); }
constexpr Axis axis_from_index(int i) { return static_cast<Axis>(i); }
constexpr bool is_polar(Axis a) { return index(a) >= 3; }
constexpr bool is_axial(Axis a) { return index(a) < 3; }

/// The axial axis a polar direction rotates about (θz → z) and the identity on axial axes.
constexpr Axis axial_of(Axis a) { return axis_from_index(index(a) % 3); }
constexpr Axis polar_of(Axis a) { return axis_from_index(index(a) % 3 + 3); }

/// True when (a, b, c) of axial axes is a cyclic (right-handed) order: (x,y,z), (y,z,x), (z,x,y).
constexpr bool is_cyclic(Axis a, Axis b, Axis c) {
  const int i = index(a) % 3, j = index(b) % 3, k = index(c) % 3;
  return j == (i + 1) % 3 && k == (j + 1) % 3;
}

/// The third axial axis, given two different axial axes.
constexpr Axis third_axial(Axis a, Axis b) {
  return axis_from_index(3 - index(a) % 3 - index(b) % 3);
}

/// Book spelling: "x", "y", "z", "θx", "θy", "θz" (UTF-8).
const char* to_string(Axis a);
/// ASCII spelling accepted by the parser and printed with --ascii: "x" .. "thz".
const char* to_ascii(Axis a);

}  // namespace visforce::tff
