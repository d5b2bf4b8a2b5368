#pragma once
// Angle constants for the whole code base. Angles are in rad throughout (the book's unit);
// degrees appear only where people read or type them (scenario files, reports), converted with
// kDeg at that edge.

#include <numbers>

namespace visforce {

inline constexpr double kPi = std::numbers::pi;
inline constexpr double kTwoPi = 2.0 * std::numbers::pi;
/// One degree in rad: `10.0 * kDeg` is 10°, `a / kDeg` is a in degrees.
inline constexpr double kDeg = std::numbers::pi / 180.0;

}  // namespace visforce
