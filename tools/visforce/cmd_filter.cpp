// visforce filter butterworth --fs HZ --fc HZ: coefficients of the 2nd-order Butterworth
// low-pass of the force loop (§3.4), printed as "b0 b1 b2 a1 a2" (a0 = 1) on one line.
#include <cstdio>
#include <memory>

#include "core/butterworth.hpp"
#include "subcommand.hpp"

namespace {

struct ButterworthOptions {
  double fs = 0.0;
  double fc = 0.0;
};

void run_butterworth(const ButterworthOptions& o) {
  const auto c = visforce::butterworth_lowpass2(o.fs, o.fc);
  if (!c.ok()) {
    char msg[160];
    std::snprintf(msg, sizeof msg, "need --fs > 0 and 0 < --fc < fs/2 (got fs = %g Hz, fc = %g Hz)",
                  o.fs, o.fc);
    throw visforce::cli::UsageError(msg);
  }
  std::printf("%.17g %.17g %.17g %.17g %.17g\n", c->b0, c->b1, c->b2, c->a1, c->a2);
}

void setup_filter(CLI::App& app) {
  auto* filter = app.add_subcommand("filter", "digital filter design");
  filter->require_subcommand(1);
  auto opts = std::make_shared<ButterworthOptions>();
  auto* bw = filter->add_subcommand(
      "butterworth",
      "2nd-order Butterworth low-pass (bilinear, prewarped): prints b0 b1 b2 a1 a2 (a0 = 1)");
  bw->add_option("--fs", opts->fs, "sample rate (Hz)")->required();
  bw->add_option("--fc", opts->fc, "-3 dB cut-off frequency (Hz), below fs/2")->required();
  bw->callback([opts] { run_butterworth(*opts); });
}

}  // namespace

VISFORCE_SUBCOMMAND(setup_filter)
