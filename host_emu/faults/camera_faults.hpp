#pragma once
// Camera faults (cam_drop, cam_black, cam_saturated, cam_occlude): the image faults are applied
// to the rendered sub-image (what the sensor delivered), the frame drop at the grabber (the
// frame never completes; the grabber fills the same buffer again). Seeded: the same seed drops
// the same frames.

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>

#include "faults/fault_spec.hpp"
#include "faults/fault_window.hpp"
#include "hal/posix/can_faults.hpp"

namespace visforce::emu {

class CameraFaultInjection {
 public:
  CameraFaultInjection(const FaultsSpec& faults, std::uint64_t seed);

  /// Whether the grabber loses the frame exposed at `exposure_us` (one draw per frame).
  bool drop_frame(TimeUs exposure_us);
  /// Edits a rendered image (width × height pixels, `stride` bytes per row) taken at `t_us`.
  void apply(TimeUs t_us, std::uint8_t* image, int width, int height, std::ptrdiff_t stride);

  std::uint64_t injected(const std::string& kind) const;
  bool handles(const std::string& kind) const;

 private:
  struct Fault {
    FaultWindow window;
    double a = 0.0, b = 0.0;  // drop: rate; occlude: fraction, level
    std::uint64_t injected = 0;
  };
  std::optional<Fault> drop_, black_, saturated_, occlude_;
  hal::posix::FaultRng rng_;
};

}  // namespace visforce::emu
