// visforce loop vision|force: closed-loop analysis of the one-dimensional vision and force
// loops of §3.3 (Fig. 3.13, Fig. 3.15). Prints `key: value` lines. See docs/control.md.
#include <cmath>
#include <complex>
#include <cstdio>
#include <iostream>
#include <string>

#include "subcommand.hpp"
#include "tff/loop_analysis.hpp"

namespace {

using visforce::tff::LoopAnalysis;

std::string num(double v) {
  if (std::isnan(v)) return "none";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char b[64];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}

std::string pole(std::complex<double> z) {
  char b[96];
  if (std::fabs(z.imag()) < 1e-12) {
    std::snprintf(b, sizeof b, "%.6g", z.real());
  } else {
    std::snprintf(b, sizeof b, "%.6g%+.6gi", z.real(), z.imag());
  }
  return b;
}

void print_loop(const char* loop, const LoopAnalysis& r) {
  std::cout << "loop: " << loop << "\n"
            << "gain: " << num(r.gain) << "\n"
            << "sample_period_s: " << num(r.sample_period_s) << "\n"
            << "stable: " << (r.stable ? "yes" : "no") << "\n"
            << "gain_margin: " << num(r.gain_margin) << "\n"
            << "marginal_gain: " << num(r.marginal_gain) << "\n"
            << "critical_gain: " << num(r.critical_gain) << "\n"
            << "overshoot_pct: " << num(r.overshoot_pct) << "\n"
            << "bandwidth_hz: " << num(r.bandwidth_hz) << "\n"
            << "dominant_damping: " << num(r.dominant_damping) << "\n"
            << "poles:";
  for (int i = 0; i < r.pole_count; ++i) std::cout << " " << pole(r.poles[i]);
  std::cout << "\n";
}

void check(bool ok, const std::string& what) {
  if (!ok) throw visforce::cli::UsageError(what);
}

void setup_loop(CLI::App& app) {
  auto* cmd = app.add_subcommand("loop", "closed-loop analysis of the vision and force loops (§3.3)");
  cmd->require_subcommand(1);

  struct VisionArgs {
    double gain = 1.0, rate = 25.0;
    int delay = 2;
  };
  static VisionArgs v;
  auto* vision = cmd->add_subcommand(
      "vision", "vision loop of Fig. 3.13: integrator with ZOH, delay z^-delay in the feedback");
  vision->add_option("--gain,-K", v.gain, "proportional gain K^vs (1/s)")->required();
  vision->add_option("--rate", v.rate, "vision sample rate (Hz)")->capture_default_str();
  vision->add_option("--delay", v.delay, "feedback delay in samples")->capture_default_str();
  vision->callback([] {
    check(v.gain > 0 && std::isfinite(v.gain), "--gain must be a positive number");
    check(v.rate > 0 && std::isfinite(v.rate), "--rate must be a positive number");
    check(v.delay >= 0 && v.delay <= visforce::tff::kMaxLoopDelay,
          "--delay must be between 0 and " + std::to_string(visforce::tff::kMaxLoopDelay));
    const auto r = visforce::tff::analyse_vision_loop({v.gain, v.rate, v.delay});
    if (!r.ok()) throw visforce::cli::Failure(std::string("analysis failed: ") + to_string(r.error()));
    print_loop("vision", r.value());
  });

  struct ForceArgs {
    double gain = 1.0, rate = 100.0, fc = 2.5;
    int delay = 1;
  };
  static ForceArgs f;
  auto* force = cmd->add_subcommand(
      "force",
      "force loop of Fig. 3.15: integrator with ZOH, unit delay and Butterworth in the feedback");
  force->add_option("--gain,-K", f.gain, "proportional gain K^f (1/s)")->required();
  force->add_option("--rate", f.rate, "control sample rate (Hz)")->capture_default_str();
  force->add_option("--fc", f.fc, "2nd-order Butterworth cut-off (Hz)")->capture_default_str();
  force->add_option("--delay", f.delay, "feedback delay in samples")->capture_default_str();
  force->callback([] {
    check(f.gain > 0 && std::isfinite(f.gain), "--gain must be a positive number");
    check(f.rate > 0 && std::isfinite(f.rate), "--rate must be a positive number");
    check(f.fc > 0 && f.fc < 0.5 * f.rate, "--fc must lie between 0 and half the --rate");
    check(f.delay >= 0 && f.delay <= visforce::tff::kMaxLoopDelay,
          "--delay must be between 0 and " + std::to_string(visforce::tff::kMaxLoopDelay));
    const auto r = visforce::tff::analyse_force_loop({f.gain, f.rate, f.fc, f.delay});
    if (!r.ok()) throw visforce::cli::Failure(std::string("analysis failed: ") + to_string(r.error()));
    print_loop("force", r.value());
  });
}

}  // namespace

VISFORCE_SUBCOMMAND(setup_loop)
