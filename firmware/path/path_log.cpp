#include "path/path_log.hpp"

#include <cmath>

#include "vision/curvature.hpp"

namespace visforce::path {

const char* to_string(AppendResult r) {
  switch (r) {
    case AppendResult::appended: return "appended";
    case AppendResult::too_close: return "too_close";
    case AppendResult::not_finite: return "not_finite";
    case AppendResult::dropped_oldest: return "dropped_oldest";
  }
  return "unknown";
}

void PathLog::clear() {
  head_ = 0;
  size_ = 0;
  dropped_ = 0;
}

void PathLog::truncate(int from) {
  if (from < 0) from = 0;
  if (from < size_) size_ = from;
}

AppendResult PathLog::append(double x, double y, double theta, std::int64_t t_us) {
  if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(theta)) return AppendResult::not_finite;
  PathEntry e;
  e.x = x;
  e.y = y;
  e.t_us = t_us;
  if (size_ == 0) {
    e.theta = theta;
    e.s = 0.0;
  } else {
    const PathEntry& last = newest();
    const double dx = x - last.x;
    const double dy = y - last.y;
    const double dist = std::hypot(dx, dy);
    // Advance along the last entry's tangent: its normal turned by ±90°.
    const double sg = tangent_sign < 0.0 ? -1.0 : 1.0;
    const double advance = sg * (-std::sin(last.theta) * dx + std::cos(last.theta) * dy);
    if (!(advance >= min_spacing_mm)) return AppendResult::too_close;
    e.theta = last.theta + vision::wrap_angle(theta - last.theta);
    e.s = last.s + dist;
  }
  AppendResult result = AppendResult::appended;
  if (size_ == kPathLogCapacity) {
    head_ = (head_ + 1) % kPathLogCapacity;
    --size_;
    ++dropped_;
    result = AppendResult::dropped_oldest;
  }
  ring_[(head_ + size_) % kPathLogCapacity] = e;
  ++size_;
  return result;
}

}  // namespace visforce::path
