#include "sensors/ft_noise.hpp"

#include <cmath>
#include <stdexcept>

namespace visforce::emu {

FtNoiseProfile FtNoiseProfile::book() { return FtNoiseProfile{}; }

FtNoiseProfile FtNoiseProfile::digital() {
  FtNoiseProfile p;
  p.sigma_force = 0.2;
  p.correlation_s = 0.0;
  p.spike_rate_hz = 0.0;
  return p;
}

FtNoise::FtNoise(const FtNoiseProfile& profile, std::uint64_t seed) : p_(profile) {
  if (p_.sigma_force < 0.0 || p_.correlation_s < 0.0 || p_.spike_rate_hz < 0.0 ||
      p_.spike_min > p_.spike_max || p_.resolution_force < 0.0 || p_.resolution_torque < 0.0) {
    throw std::invalid_argument("FtNoise: bad profile");
  }
  reseed(seed);
}

void FtNoise::reseed(std::uint64_t seed) {
  rng_.reseed(seed);
  started_ = false;
}

double FtNoise::uniform() { return rng_.uniform(); }

double FtNoise::normal() {  // Box-Muller (one of the pair)
  const double u1 = uniform(), u2 = uniform();
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
}

void FtNoise::schedule_spike(int i, double after_s) {
  if (p_.spike_rate_hz <= 0.0) {
    spike_start_(i) = INFINITY;
    return;
  }
  spike_start_(i) = after_s - std::log(uniform()) / p_.spike_rate_hz;
  const double amp = p_.spike_min + (p_.spike_max - p_.spike_min) * uniform();
  spike_value_(i) = uniform() < 0.5 ? -amp : amp;
}

Wrench FtNoise::sample(TimeUs t_us) {
  const double t = 1e-6 * static_cast<double>(t_us);
  Wrench n;
  if (!started_) {
    started_ = true;
    t_last_ = t;
    for (int i = 0; i < 6; ++i) {
      ou_(i) = normal();  // stationary start
      schedule_spike(i, t);
    }
  }
  const double dt = std::max(0.0, t - t_last_);
  t_last_ = t;
  const double rho = p_.correlation_s > 0.0 ? std::exp(-dt / p_.correlation_s) : 0.0;
  const double gain = std::sqrt(std::max(0.0, 1.0 - rho * rho));
  for (int i = 0; i < 6; ++i) {
    ou_(i) = rho * ou_(i) + gain * normal();
    // Spikes that ended before t are replaced by the next one.
    while (t >= spike_start_(i) + p_.spike_duration_s) {
      schedule_spike(i, spike_start_(i) + p_.spike_duration_s);
    }
    const double spike = t >= spike_start_(i) ? spike_value_(i) : 0.0;
    const double scale = i < 3 ? 1.0 : p_.torque_scale_mm;
    n(i) = scale * (p_.sigma_force * ou_(i) + spike);
  }
  return n;
}

Wrench FtNoise::quantise(const Wrench& w) const {
  Wrench q = w;
  for (int i = 0; i < 6; ++i) {
    const double r = i < 3 ? p_.resolution_force : p_.resolution_torque;
    if (r > 0.0) q(i) = r * std::round(w(i) / r);
  }
  return q;
}

}  // namespace visforce::emu
