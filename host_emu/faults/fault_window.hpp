#pragma once
// A fault's time window in simulated microseconds: active for from <= t < to.

#include <cmath>
#include <cstdint>
#include <limits>

#include "faults/fault_spec.hpp"
#include "visforce/hal/clock.hpp"

namespace visforce::emu {

struct FaultWindow {
  TimeUs from_us = 0;
  TimeUs to_us = std::numeric_limits<TimeUs>::max();

  static FaultWindow of(const FaultSpec& f) {
    FaultWindow w;
    w.from_us = static_cast<TimeUs>(std::llround(f.from_s * 1e6));
    if (std::isfinite(f.to_s)) w.to_us = static_cast<TimeUs>(std::llround(f.to_s * 1e6));
    return w;
  }
  bool contains(TimeUs t) const { return t >= from_us && t < to_us; }
};

}  // namespace visforce::emu
