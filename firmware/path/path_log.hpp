#pragma once
// The path log of §6.4.5: the look-ahead table of the desired tool path, one entry per image,
// each the corrected offset contour pose (6.14) in the contour plane (x, y, θ) extended with its
// arc length s. Matching (6.15)-(6.17) and the curvature fit (6.19) read it.
//
// Storage is a fixed ring of the last kPathLogCapacity entries. The oldest entry is dropped when
// the ring is full: matching only needs the entries from a little behind the tool to the camera
// ahead of it. Capacity: the look-ahead r_AB / (v·T^vs) entries plus m/2 behind plus margin;
// at the slowest useful speed (5 mm/s, §7.4: tracking fails below) with r_AB = 55 mm and
// T^vs = 40 ms that is 275 + 8 entries, so 512 entries (20 s at 25 Hz) leave a wide margin.
//
// Angles: θ is the angle in the contour plane of the logged frame's x axis (the contour normal
// of (6.11)), counter-clockwise about the plane normal (abs z). The log unwraps it so that θ
// is continuous along the path and dθ/ds is the signed curvature of the path in the direction
// of travel (positive for a left turn seen from above). Arc length grows along the direction
// of travel, which is the logged normal turned by +90° (`tangent_sign` = +1: the normal points
// away from an object on the left of the direction of travel) or by −90° (−1). An entry that
// does not advance along the last entry's tangent by at least `min_spacing_mm` is refused (the
// camera stood still or measured behind the last entry), which keeps the curvature fit well
// posed.

#include <cstddef>
#include <cstdint>
#include <span>

#include "core/status.hpp"

namespace visforce::path {

/// Entries kept (see file comment).
inline constexpr int kPathLogCapacity = 512;

struct PathEntry {
  double x = 0.0;      ///< mm, contour plane (abs)
  double y = 0.0;      ///< mm
  double theta = 0.0;  ///< rad, unwrapped (see file comment)
  double s = 0.0;      ///< arc length along the logged path (mm)
  std::int64_t t_us = 0;  ///< time stamp of the image the entry comes from
};

enum class AppendResult : std::uint8_t {
  appended = 0,
  too_close,     ///< does not advance along the path by min_spacing_mm: refused
  not_finite,    ///< NaN/inf input: refused
  dropped_oldest ///< appended; the ring was full and the oldest entry was dropped
};
const char* to_string(AppendResult r);

class PathLog {
 public:
  /// Smallest advance along the path tangent accepted for a new entry (mm).
  double min_spacing_mm = 0.05;
  /// Direction of travel relative to the logged normal (see file comment).
  double tangent_sign = 1.0;

  void clear();
  /// Appends one measurement. No allocation.
  AppendResult append(double x, double y, double theta, std::int64_t t_us);

  int size() const { return size_; }
  bool empty() const { return size_ == 0; }
  /// Logical index 0 = oldest kept entry, size()-1 = newest. No range check beyond an assert-
  /// free clamp: callers use 0 <= i < size().
  const PathEntry& at(int i) const {
    if (i >= size_) i = size_ - 1;
    if (i < 0) i = 0;
    return ring_[(head_ + i) % kPathLogCapacity];
  }
  const PathEntry& newest() const { return at(size_ - 1); }
  /// The entries oldest first as two contiguous runs of the ring (the second empty unless the
  /// ring wraps): a scan over the whole log without the index arithmetic of at().
  std::span<const PathEntry> first_run() const {
    const int n = head_ + size_ <= kPathLogCapacity ? size_ : kPathLogCapacity - head_;
    return {ring_ + head_, static_cast<std::size_t>(n)};
  }
  std::span<const PathEntry> second_run() const {
    const int n = head_ + size_ <= kPathLogCapacity ? 0 : head_ + size_ - kPathLogCapacity;
    return {ring_, static_cast<std::size_t>(n)};
  }
  /// Entries dropped from the front since clear() (logical index i is global index i + dropped()).
  std::int64_t dropped() const { return dropped_; }

  /// Replaces the entries with logical index >= `from` (e.g. those logged around a corner) by
  /// nothing; later appends continue from entry `from - 1`.
  void truncate(int from);

 private:
  PathEntry ring_[kPathLogCapacity] = {};
  int head_ = 0;  ///< physical index of the oldest entry
  int size_ = 0;
  std::int64_t dropped_ = 0;
};

}  // namespace visforce::path
