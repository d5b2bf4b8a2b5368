#pragma once
// Force/torque measurement noise of the SCHUNK FT 450/45 as the book saw it (§3.4; docs/
// emulator.md, "Force sensor noise"). The SCHUNK sensor node adds it to the true wrench of each
// sample it sends; this model knows nothing of CAN.
//
// Per wrench component, independently:
//   * a broadband Gaussian noise with stationary standard deviation σ and correlation time τ
//     (an Ornstein-Uhlenbeck process, exactly discretised for any sample spacing, so the
//     statistics do not depend on the rate at which the node samples);
//   * occasional spikes: a Poisson process of rate λ, each spike a rectangular pulse of random
//     sign, amplitude uniform in [A_min, A_max] and duration T_s;
//   * quantisation to the sensor's resolution (quantise(), applied to signal + noise).
// Torque components use the force parameters scaled by `torque_scale_mm` (N·mm per N).
// Deterministic for a seed. Allocation-free.

#include <cstdint>

#include "core/types.hpp"
#include "plant/random.hpp"

namespace visforce::emu {

struct FtNoiseProfile {
  double sigma_force = 0.7;        ///< N
  double correlation_s = 0.002;    ///< s (analogue stage bandwidth ~80 Hz)
  double spike_rate_hz = 0.2;      ///< per component
  double spike_min = 4.0;          ///< N
  double spike_max = 8.0;          ///< N
  double spike_duration_s = 0.01;  ///< one resampling period of the analogue stage
  double torque_scale_mm = 100.0;  ///< torque noise per force noise: 45 N·m / 450 N
  double resolution_force = 0.35;  ///< N (§3.4 footnote 17)
  double resolution_torque = 35.0; ///< N·mm (the same fraction of the torque range)

  /// The book's level (§3.4): about 3.5 N peak to peak over a second at 100 Hz, occasional
  /// peaks up to about 10 N with the drives on, 0.35 N resolution. The default.
  static FtNoiseProfile book();
  /// A cleaner, all-digital chain (no analogue re-sampling stage, footnote 16): white noise of
  /// σ = 0.2 N, no spikes, the sensor's own 0.35 N resolution.
  static FtNoiseProfile digital();
};

class FtNoise {
 public:
  explicit FtNoise(const FtNoiseProfile& profile = FtNoiseProfile::book(), std::uint64_t seed = 1);
  /// The noise (N, N·mm) of the sample taken at time t (µs; non-decreasing between calls).
  Wrench sample(TimeUs t);
  /// Rounds each component to the sensor resolution.
  Wrench quantise(const Wrench& w) const;
  const FtNoiseProfile& profile() const { return p_; }
  void reseed(std::uint64_t seed);

 private:
  double uniform();  // (0, 1)
  double normal();
  void schedule_spike(int i, double after_s);

  FtNoiseProfile p_;
  Xoshiro256 rng_;
  bool started_ = false;
  double t_last_ = 0.0;
  Vec6 ou_ = Vec6::Zero();
  Vec6 spike_start_ = Vec6::Zero(), spike_value_ = Vec6::Zero();
};

}  // namespace visforce::emu
