#include "tff/loop_analysis.hpp"

#include <cmath>
#include <limits>

#include "core/butterworth.hpp"
#include "core/units.hpp"

namespace visforce::tff {

namespace {

using Complex = std::complex<double>;
constexpr double kEps = std::numeric_limits<double>::epsilon();
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

Polynomial monomial(int degree, double coefficient) {
  Polynomial p;
  p.degree = degree;
  p.c[degree] = coefficient;
  return p;
}

Polynomial linear(double c0, double c1) {
  Polynomial p;
  p.degree = 1;
  p.c[0] = c0;
  p.c[1] = c1;
  return p;
}

}  // namespace

const char* to_string(LoopError e) {
  switch (e) {
    case LoopError::ok: return "ok";
    case LoopError::invalid_argument: return "invalid_argument";
    case LoopError::no_convergence: return "no_convergence";
  }
  return "unknown";
}

double Polynomial::eval(double z) const {
  double r = 0.0;
  for (int i = degree; i >= 0; --i) r = r * z + c[i];
  return r;
}

std::complex<double> Polynomial::eval(std::complex<double> z) const {
  Complex r = 0.0;
  for (int i = degree; i >= 0; --i) r = r * z + c[i];
  return r;
}

Polynomial poly_mul(const Polynomial& a, const Polynomial& b) {
  Polynomial r;
  r.degree = a.degree + b.degree;
  if (r.degree > kMaxLoopOrder) r.degree = kMaxLoopOrder;  // callers keep within capacity
  for (int i = 0; i <= a.degree; ++i) {
    for (int j = 0; j <= b.degree && i + j <= kMaxLoopOrder; ++j) r.c[i + j] += a.c[i] * b.c[j];
  }
  return r;
}

Polynomial poly_axpy(double k, const Polynomial& a, const Polynomial& b) {
  Polynomial r;
  r.degree = a.degree > b.degree ? a.degree : b.degree;
  for (int i = 0; i <= r.degree; ++i) {
    r.c[i] = (i <= a.degree ? k * a.c[i] : 0.0) + (i <= b.degree ? b.c[i] : 0.0);
  }
  while (r.degree > 0 && r.c[r.degree] == 0.0) --r.degree;
  return r;
}

int polynomial_roots(const Polynomial& p, std::complex<double>* roots) {
  int n = p.degree;
  while (n > 0 && p.c[n] == 0.0) --n;
  if (n <= 0 || !std::isfinite(p.c[n])) return n == 0 ? 0 : -1;
  int found = 0;
  int low = 0;
  while (low < n && p.c[low] == 0.0) {  // roots at z = 0
    roots[found++] = 0.0;
    ++low;
  }
  const int m = n - low;  // degree of the remaining polynomial a(z) = sum a[i] z^i
  double a[kMaxLoopOrder + 1] = {};
  for (int i = 0; i <= m; ++i) {
    a[i] = p.c[i + low] / p.c[n];
    if (!std::isfinite(a[i])) return -1;
  }
  if (m == 0) return found;
  Complex* z = roots + found;
  // Start on a circle whose radius is the geometric mean of the root magnitudes.
  const double r0 = std::pow(std::fabs(a[0]), 1.0 / m);
  for (int k = 0; k < m; ++k) z[k] = std::polar(r0 > 0 ? r0 : 1.0, 2.0 * kPi * k / m + 0.4);
  bool done[kMaxLoopOrder] = {};
  bool converged = false;
  for (int iter = 0; iter < 500 && !converged; ++iter) {
    converged = true;
    for (int k = 0; k < m; ++k) {
      if (done[k]) continue;
      Complex f = 1.0, df = 0.0;  // monic: leading coefficient 1
      double bound = 1.0;          // sum |a_i| |z|^i, for the rounding-error test
      const double az = std::abs(z[k]);
      for (int i = m - 1; i >= 0; --i) {
        df = df * z[k] + f;
        f = f * z[k] + a[i];
        bound = bound * az + std::fabs(a[i]);
      }
      if (std::abs(f) <= 8.0 * kEps * bound) {  // at the rounding-error level: a root
        done[k] = true;
        continue;
      }
      converged = false;
      const Complex ratio = f / df;
      Complex sum = 0.0;
      for (int j = 0; j < m; ++j) {
        if (j != k) sum += 1.0 / (z[k] - z[j]);
      }
      Complex w = ratio / (1.0 - ratio * sum);  // Aberth-Ehrlich correction
      if (!std::isfinite(w.real()) || !std::isfinite(w.imag())) w = Complex(1e-3, 1e-3);
      z[k] -= w;
      if (std::abs(w) <= 4.0 * kEps * (1.0 + std::abs(z[k]))) done[k] = true;
    }
  }
  if (!converged) {
    // Multiple roots converge slowly; accept them when the corrections became tiny.
    for (int k = 0; k < m; ++k) {
      if (!std::isfinite(z[k].real()) || !std::isfinite(z[k].imag())) return -1;
    }
  }
  found += m;
  // Insertion sort by decreasing magnitude (ties: positive imaginary part first).
  for (int i = 1; i < found; ++i) {
    const Complex v = roots[i];
    int j = i - 1;
    while (j >= 0 && (std::abs(roots[j]) < std::abs(v) ||
                      (std::abs(roots[j]) == std::abs(v) && roots[j].imag() < v.imag()))) {
      roots[j + 1] = roots[j];
      --j;
    }
    roots[j + 1] = v;
  }
  return found;
}

// (3.9), (3.10)
Result<LoopModel, LoopError> vision_loop_model(const VisionLoopParams& p) {
  if (!(p.rate_hz > 0.0) || !std::isfinite(p.rate_hz) || p.delay_samples < 0 ||
      p.delay_samples > kMaxLoopDelay) {
    return LoopError::invalid_argument;
  }
  LoopModel m;
  m.sample_period_s = 1.0 / p.rate_hz;
  m.ng = monomial(0, m.sample_period_s);  // T / (z - 1)
  m.dg = linear(-1.0, 1.0);
  m.nh = monomial(0, 1.0);  // z^-d
  m.dh = monomial(p.delay_samples, 1.0);
  return m;
}

// (3.9)
Result<LoopModel, LoopError> force_loop_model(const ForceLoopParams& p) {
  if (!(p.rate_hz > 0.0) || !std::isfinite(p.rate_hz) || p.delay_samples < 0 ||
      p.delay_samples > kMaxLoopDelay) {
    return LoopError::invalid_argument;
  }
  const Result<BiquadCoefficients> f = butterworth_lowpass2(p.rate_hz, p.cutoff_hz);
  if (!f.ok()) return LoopError::invalid_argument;
  LoopModel m;
  m.sample_period_s = 1.0 / p.rate_hz;
  m.ng = monomial(0, m.sample_period_s);
  m.dg = linear(-1.0, 1.0);
  // Feedback: z^-d · (b0 z^2 + b1 z + b2) / (z^2 + a1 z + a2).
  Polynomial num;
  num.degree = 2;
  num.c[2] = f->b0;
  num.c[1] = f->b1;
  num.c[0] = f->b2;
  Polynomial den;
  den.degree = 2;
  den.c[2] = 1.0;
  den.c[1] = f->a1;
  den.c[0] = f->a2;
  m.nh = num;
  m.dh = poly_mul(monomial(p.delay_samples, 1.0), den);
  return m;
}

Polynomial characteristic(const LoopModel& m, double gain) {
  return poly_axpy(gain, poly_mul(m.ng, m.nh), poly_mul(m.dg, m.dh));
}

namespace {

bool model_fits(const LoopModel& m) {
  return m.dg.degree + m.dh.degree <= kMaxLoopOrder && m.ng.degree + m.nh.degree <= kMaxLoopOrder &&
         m.ng.degree + m.dh.degree <= kMaxLoopOrder && m.sample_period_s > 0.0;
}

// Largest pole magnitude at `gain`; -1 when the roots could not be found.
double spectral_radius(const LoopModel& m, double gain) {
  Complex roots[kMaxLoopOrder];
  const int n = polynomial_roots(characteristic(m, gain), roots);
  if (n < 0) return -1.0;
  return n > 0 ? std::abs(roots[0]) : 0.0;
}

// 1: dominant pole complex, 0: real, -1: failure.
int dominant_is_complex(const LoopModel& m, double gain) {
  Complex roots[kMaxLoopOrder];
  const int n = polynomial_roots(characteristic(m, gain), roots);
  if (n < 0) return -1;
  if (n == 0) return 0;
  return std::fabs(roots[0].imag()) > 1e-6 * (1.0 + std::abs(roots[0])) ? 1 : 0;
}

// Closed-loop y/r = K ng dh / char at z.
Complex closed_loop(const LoopModel& m, double gain, const Polynomial& den, Complex z) {
  return gain * m.ng.eval(z) * m.dh.eval(z) / den.eval(z);
}

double step_overshoot_pct(const LoopModel& m, double gain, const Polynomial& den, double radius) {
  const Polynomial num = poly_mul(m.ng, m.dh);
  const int N = den.degree;
  // Difference equation in delay form: y[k] = sum b_j u[k-j] - sum_{j>=1} a_j y[k-j].
  double a[kMaxLoopOrder + 1] = {}, b[kMaxLoopOrder + 1] = {};
  for (int j = 0; j <= N; ++j) {
    a[j] = den.c[N - j] / den.c[N];
    b[j] = (N - j <= num.degree ? gain * num.c[N - j] : 0.0) / den.c[N];
  }
  const double y_ss = gain * num.eval(1.0) / den.eval(1.0);
  // Long enough for the slowest mode to decay to 1e-12 of its start.
  double steps = 200.0 + 20.0 * N;
  if (radius > 0.0 && radius < 1.0) steps += std::log(1e-12) / std::log(radius);
  if (steps > 2e6) steps = 2e6;
  double hist[kMaxLoopOrder + 1] = {};  // y[k-1], y[k-2], ... (ring)
  int head = 0;
  double peak = -kInf;
  for (long k = 0; k < static_cast<long>(steps); ++k) {
    double y = 0.0;
    for (int j = 0; j <= N; ++j) {
      if (k - j >= 0) y += b[j];  // unit step input
    }
    for (int j = 1; j <= N; ++j) y -= a[j] * hist[(head + j - 1) % (N + 1)];
    head = (head + N) % (N + 1);  // shift: the new value becomes y[k-1] of the next step
    hist[head] = y;
    if (y > peak) peak = y;
  }
  if (!(y_ss != 0.0) || !std::isfinite(peak)) return kNaN;
  const double os = (peak - y_ss) / std::fabs(y_ss) * 100.0;
  return os > 1e-7 ? os : 0.0;  // below 1e-9 of the step: rounding, not overshoot
}

double bandwidth(const LoopModel& m, double gain, const Polynomial& den) {
  const double T = m.sample_period_s;
  const double dc = std::abs(closed_loop(m, gain, den, Complex(1.0, 0.0)));
  const double level = dc / std::sqrt(2.0);
  auto mag = [&](double f_hz) {
    return std::abs(closed_loop(m, gain, den, std::polar(1.0, 2.0 * kPi * f_hz * T)));
  };
  const double nyquist = 0.5 / T;
  constexpr int kScan = 4000;
  double prev = 0.0;
  for (int i = 1; i <= kScan; ++i) {
    const double f = nyquist * i / kScan;
    if (mag(f) < level) {
      double lo = prev, hi = f;
      for (int it = 0; it < 60; ++it) {
        const double mid = 0.5 * (lo + hi);
        (mag(mid) < level ? hi : lo) = mid;
      }
      return 0.5 * (lo + hi);
    }
    prev = f;
  }
  return kNaN;
}

}  // namespace

Result<double, LoopError> marginal_gain(const LoopModel& m) {
  if (!model_fits(m)) return LoopError::invalid_argument;
  double lo = 1e-6;
  const double r_lo = spectral_radius(m, lo);
  if (r_lo < 0.0) return LoopError::no_convergence;
  if (r_lo >= 1.0) return 0.0;  // unstable for any positive gain
  double hi = lo;
  for (;;) {
    hi *= 2.0;
    if (hi > 1e9) return kInf;
    const double r = spectral_radius(m, hi);
    if (r < 0.0) return LoopError::no_convergence;
    if (r >= 1.0) break;
    lo = hi;
  }
  for (int it = 0; it < 100 && hi - lo > 1e-13 * hi; ++it) {
    const double mid = 0.5 * (lo + hi);
    const double r = spectral_radius(m, mid);
    if (r < 0.0) return LoopError::no_convergence;
    (r >= 1.0 ? hi : lo) = mid;
  }
  return 0.5 * (lo + hi);
}

Result<LoopAnalysis, LoopError> analyse_loop(const LoopModel& m, double gain) {
  if (!model_fits(m) || !(gain > 0.0) || !std::isfinite(gain)) return LoopError::invalid_argument;
  LoopAnalysis r;
  r.gain = gain;
  r.sample_period_s = m.sample_period_s;
  const Polynomial den = characteristic(m, gain);
  r.pole_count = polynomial_roots(den, r.poles);
  if (r.pole_count < 0) return LoopError::no_convergence;
  const double radius = r.pole_count > 0 ? std::abs(r.poles[0]) : 0.0;
  r.stable = radius < 1.0;

  const Result<double, LoopError> km = marginal_gain(m);
  if (!km.ok()) return km.error();
  r.marginal_gain = km.value();
  r.gain_margin = r.marginal_gain / gain;

  // Critical damping: scan (log-spaced) below the marginal gain for the first gain whose
  // dominant pole is complex, then bisect.
  r.critical_gain = kNaN;
  const double top = std::isfinite(r.marginal_gain) ? r.marginal_gain : 1e6;
  constexpr int kScan = 400;
  double prev = top * 1e-4;
  if (dominant_is_complex(m, prev) == 0) {
    for (int i = 1; i <= kScan; ++i) {
      const double k = top * std::pow(10.0, -4.0 + 4.0 * i / kScan);
      const int c = dominant_is_complex(m, k);
      if (c < 0) return LoopError::no_convergence;
      if (c == 1) {
        double lo = prev, hi = k;
        for (int it = 0; it < 80 && hi - lo > 1e-12 * hi; ++it) {
          const double mid = 0.5 * (lo + hi);
          (dominant_is_complex(m, mid) == 1 ? hi : lo) = mid;
        }
        r.critical_gain = 0.5 * (lo + hi);
        break;
      }
      prev = k;
    }
  }

  if (r.stable) {
    r.overshoot_pct = step_overshoot_pct(m, gain, den, radius);
    r.bandwidth_hz = bandwidth(m, gain, den);
  } else {
    r.overshoot_pct = kInf;
    r.bandwidth_hz = kNaN;
  }
  if (r.pole_count > 0) {
    const Complex z = r.poles[0];
    if (std::abs(z) == 0.0) {
      r.dominant_damping = 1.0;
    } else {
      const Complex s = std::log(z) / m.sample_period_s;
      r.dominant_damping = std::abs(s) > 0.0 ? -s.real() / std::abs(s) : 0.0;
    }
  }
  return r;
}

Result<LoopAnalysis, LoopError> analyse_vision_loop(const VisionLoopParams& p) {
  const Result<LoopModel, LoopError> m = vision_loop_model(p);
  if (!m.ok()) return m.error();
  return analyse_loop(m.value(), p.gain);
}

Result<LoopAnalysis, LoopError> analyse_force_loop(const ForceLoopParams& p) {
  const Result<LoopModel, LoopError> m = force_loop_model(p);
  if (!m.ok()) return m.error();
  return analyse_loop(m.value(), p.gain);
}

}  // namespace visforce::tff
