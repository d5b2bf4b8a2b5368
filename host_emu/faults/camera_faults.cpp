#include "faults/camera_faults.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace visforce::emu {

CameraFaultInjection::CameraFaultInjection(const FaultsSpec& faults, std::uint64_t seed)
    : rng_(seed * 0xD1B54A32D192ED03ull + 0x5EEDull) {
  if (const FaultSpec* f = faults.find("cam_drop")) drop_ = Fault{FaultWindow::of(*f), f->param("rate"), 0.0, 0};
  if (const FaultSpec* f = faults.find("cam_black")) black_ = Fault{FaultWindow::of(*f), 0.0, 0.0, 0};
  if (const FaultSpec* f = faults.find("cam_saturated")) saturated_ = Fault{FaultWindow::of(*f), 0.0, 0.0, 0};
  if (const FaultSpec* f = faults.find("cam_occlude")) {
    occlude_ = Fault{FaultWindow::of(*f), f->param("fraction"), f->param("level"), 0};
  }
}

bool CameraFaultInjection::handles(const std::string& kind) const {
  return kind == "cam_drop" || kind == "cam_black" || kind == "cam_saturated" || kind == "cam_occlude";
}

bool CameraFaultInjection::drop_frame(TimeUs exposure_us) {
  if (!drop_) return false;
  const double u = rng_.uniform();
  if (!drop_->window.contains(exposure_us) || !(u < drop_->a)) return false;
  ++drop_->injected;
  return true;
}

void CameraFaultInjection::apply(TimeUs t, std::uint8_t* image, int width, int height, std::ptrdiff_t stride) {
  if (image == nullptr || width <= 0 || height <= 0) return;
  auto fill_rows = [&](int rows, std::uint8_t value) {
    for (int y = 0; y < rows; ++y) std::memset(image + y * stride, value, static_cast<std::size_t>(width));
  };
  if (black_ && black_->window.contains(t)) {
    fill_rows(height, 0);
    ++black_->injected;
  }
  if (saturated_ && saturated_->window.contains(t)) {
    fill_rows(height, 255);
    ++saturated_->injected;
  }
  if (occlude_ && occlude_->window.contains(t)) {
    const int rows = std::clamp(static_cast<int>(std::lround(occlude_->a * height)), 0, height);
    fill_rows(rows, static_cast<std::uint8_t>(occlude_->b));
    ++occlude_->injected;
  }
}

std::uint64_t CameraFaultInjection::injected(const std::string& kind) const {
  const std::optional<Fault>* f = nullptr;
  if (kind == "cam_drop") f = &drop_;
  if (kind == "cam_black") f = &black_;
  if (kind == "cam_saturated") f = &saturated_;
  if (kind == "cam_occlude") f = &occlude_;
  return f != nullptr && f->has_value() ? (*f)->injected : 0;
}

}  // namespace visforce::emu
