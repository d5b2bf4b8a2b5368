#include "faults/encoder_faults.hpp"

#include <algorithm>
#include <cmath>

namespace visforce::emu {

EncoderFaultInjection::EncoderFaultInjection(const FaultsSpec& faults) {
  if (const FaultSpec* f = faults.find("enc_glitch")) {
    Glitch g;
    g.window = FaultWindow::of(*f);
    const auto duration = static_cast<TimeUs>(std::llround(f->param("duration_s") * 1e6));
    if (g.window.to_us - g.window.from_us > duration) g.window.to_us = g.window.from_us + duration;
    g.joint = static_cast<int>(f->param("joint")) - 1;
    g.offset = f->param("rad");
    glitch_ = g;
  }
}

void EncoderFaultInjection::apply(TimeUs t, JointVec& q_motor, bool count) {
  if (!glitch_ || !glitch_->window.contains(t)) return;
  q_motor(glitch_->joint) += glitch_->offset;
  if (count) ++glitch_->injected;
}

std::uint64_t EncoderFaultInjection::injected(const std::string& kind) const {
  return kind == "enc_glitch" && glitch_ ? glitch_->injected : 0;
}

}  // namespace visforce::emu
