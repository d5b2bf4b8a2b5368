#include "faults/ft_faults.hpp"

#include <cmath>

namespace visforce::emu {

FtFaultInjection::FtFaultInjection(const FaultsSpec& faults) {
  if (const FaultSpec* f = faults.find("ft_saturate")) {
    saturate_ = Gauge{FaultWindow::of(*f), static_cast<std::size_t>(f->param("gauge")), 0};
  }
  if (const FaultSpec* f = faults.find("ft_stuck")) {
    stuck_ = Gauge{FaultWindow::of(*f), static_cast<std::size_t>(f->param("gauge")), 0};
  }
  if (const FaultSpec* f = faults.find("ft_drift")) {
    drift_ = Drift{FaultWindow::of(*f), f->param("n_per_s"), static_cast<int>(f->param("axis")), 0};
  }
}

bool FtFaultInjection::handles(const std::string& kind) const {
  return kind == "ft_saturate" || kind == "ft_drift" || kind == "ft_stuck";
}

void FtFaultInjection::attach(SchunkNode& node) {
  node_ = &node;
  if (any()) node.set_gauge_fault([this](TimeUs now, std::array<double, 6>& g) { apply(now, g); });
}

void FtFaultInjection::apply(TimeUs now, std::array<double, 6>& g) {
  if (drift_ && drift_->window.contains(now) && node_ != nullptr) {
    // The bias grows from the window's start: the gauges carry the load the drift amounts to.
    Wrench dW = Wrench::Zero();
    dW(drift_->axis) = drift_->rate * static_cast<double>(now - drift_->window.from_us) * 1e-6;
    const std::array<double, 6> d = node_->gauge_delta_for(dW);
    for (std::size_t i = 0; i < 6; ++i) g[i] += d[i];
    ++drift_->injected;
  }
  if (stuck_) {
    if (stuck_->window.contains(now)) {
      // Frozen at the value it had when it broke.
      if (!stuck_value_) stuck_value_ = std::round(g[stuck_->gauge]);
      g[stuck_->gauge] = *stuck_value_;
      ++stuck_->injected;
    } else {
      stuck_value_.reset();
    }
  }
  if (saturate_ && saturate_->window.contains(now) && node_ != nullptr) {
    // Beyond the rail; the node's ADC clips it there.
    g[saturate_->gauge] = 2.0 * static_cast<double>(node_->config().gauge_rail);
    ++saturate_->injected;
  }
}

std::uint64_t FtFaultInjection::injected(const std::string& kind) const {
  if (kind == "ft_saturate") return saturate_ ? saturate_->injected : 0;
  if (kind == "ft_stuck") return stuck_ ? stuck_->injected : 0;
  if (kind == "ft_drift") return drift_ ? drift_->injected : 0;
  return 0;
}

}  // namespace visforce::emu
