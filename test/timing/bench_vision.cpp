// Timing of the vision partition's image work.
//   BM_VisionStep128: one vision step of §6 on a 128×128 image: 9 ISEF scan lines with the
//     tracking window, the TLS tangent (6.9), the contour chain (6.10)–(6.14), curvature over
//     9 tangents (3.21) and a matching stub (nearest entry of a 64-entry path log, (6.18)).
//   BM_RelativeArea256: relative area (3.15)–(3.17) and XS/YS/XYS (A.29)–(A.31) on 256×256.
//   BM_IsefScan128: the firmware's contour scan alone (9 ISEF lines, step-area sub-pixel
//     position, TLS tangent) on a noisy (σ = 2) anti-aliased edge; BM_SobelParabolaScan128 the
//     OpenCV baseline on the same image: 3×3 Sobel over the same 9 rows, the |gradient| peak of
//     each row with a parabola through it and its neighbours, the same TLS fit (built only when
//     CMake finds OpenCV).
//   `bench_vision --precision [--blur=PX]` prints the precision figures of both on synthetic
//     edges of known geometry (synthetic_images.hpp, make_aa_edge): shift and angle errors
//     (max and RMS over 21 sub-pixel shifts × 9 angles, −4°…4°, no noise) and the noise
//     standard deviation of x_p and θ (σ = 2 grey levels, 15 geometries × 200 images).
// The book's TI C40 needed 10–15 ms per image for the first (Appendix D).
//
// Instruction counts: `bench_vision --callgrind=vision_step|relarea --iterations=N` runs the
// step N times without the benchmark library, for valgrind --tool=callgrind (see docs/vision.md).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <random>
#include <span>
#include <string>

#include "core/least_squares.hpp"
#include "vision/contour_geometry.hpp"
#include "vision/contour_scanner.hpp"
#include "vision/curvature.hpp"
#include "vision/image.hpp"
#include "vision/relative_area.hpp"

#include "synthetic_images.hpp"

#ifdef VISFORCE_HAVE_OPENCV
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#endif

namespace {

using namespace visforce;
using namespace visforce::vision;

using timing::make_aa_edge;
using timing::make_edge;

// What the precision figures compare: the contour's x_p (at y_p = 0) and θ of (6.9).
struct LineEstimate {
  double x_p = 0.0;
  double theta = 0.0;
  bool ok = false;
};

LineEstimate isef_scan_estimate(const ImageView& img, const ScanConfig& cfg) {
  const ContourScan s = scan_contour(img, cfg);
  return {s.tangent.x_p, s.tangent.theta, s.ok()};
}

#ifdef VISFORCE_HAVE_OPENCV
// The baseline: OpenCV's 3×3 Sobel (x derivative) over the scan's 9 rows, the |gradient| peak
// of each row refined by a parabola through it and its two neighbours, the TLS tangent (6.9).
LineEstimate sobel_scan_estimate(const ImageView& img) {
  const cv::Mat m(img.height(), img.width(), CV_8U, const_cast<std::uint8_t*>(img.data()),
                  static_cast<std::size_t>(img.stride()));
  const int v_c = img.height() / 2;
  const double c_x = 0.5 * (img.width() - 1), c_y = 0.5 * (img.height() - 1);
  cv::Mat grad;
  cv::Sobel(m.rowRange(v_c - 9, v_c + 10), grad, CV_16S, 1, 0, 3);
  std::array<double, 9> xs{}, ys{};
  for (int k = 0; k < 9; ++k) {
    const short* g = grad.ptr<short>(1 + 2 * k);
    int best = 1, best_v = -1;
    for (int u = 1; u < img.width() - 1; ++u) {
      const int v = std::abs(static_cast<int>(g[u]));
      if (v > best_v) {
        best_v = v;
        best = u;
      }
    }
    const double gm = std::abs(static_cast<int>(g[best - 1])), g0 = best_v, gp = std::abs(static_cast<int>(g[best + 1]));
    const double den = gm - 2.0 * g0 + gp;
    xs[static_cast<std::size_t>(k)] = best + (den != 0.0 ? 0.5 * (gm - gp) / den : 0.0) - c_x;
    ys[static_cast<std::size_t>(k)] = c_y - (v_c - 8 + 2 * k);
  }
  const auto fit = fit_line_tls(std::span<const double>(xs.data(), 9), std::span<const double>(ys.data(), 9));
  if (!fit) return {};
  return {fit->b, contour_angle(*fit), true};
}
#endif

struct Precision {
  double shift_max = 0, shift_rms = 0, angle_max_deg = 0, angle_rms_deg = 0, noise_x = 0, noise_theta_deg = 0;
  int failed = 0;
};

template <class Estimator>
Precision measure_precision(Estimator&& estimate, double blur) {
  constexpr double kDeg = 3.14159265358979323846 / 180.0;
  Precision p;
  ImageBuffer<kContourImageSide, kContourImageSide> img;
  int n = 0;
  for (int ia = -4; ia <= 4; ++ia) {
    for (int is = 0; is <= 20; ++is) {
      const double theta = ia * kDeg, x0 = is * 0.05 - 0.5;
      make_aa_edge(img, x0, theta, blur);
      const LineEstimate e = estimate(img.view());
      if (!e.ok) {
        ++p.failed;
        continue;
      }
      const double ds = e.x_p - x0, da = (e.theta - theta) / kDeg;
      p.shift_max = std::max(p.shift_max, std::fabs(ds));
      p.angle_max_deg = std::max(p.angle_max_deg, std::fabs(da));
      p.shift_rms += ds * ds;
      p.angle_rms_deg += da * da;
      ++n;
    }
  }
  p.shift_rms = std::sqrt(p.shift_rms / std::max(n, 1));
  p.angle_rms_deg = std::sqrt(p.angle_rms_deg / std::max(n, 1));
  std::mt19937_64 rng(7);
  double var_x = 0, var_t = 0;
  int groups = 0;
  for (int ia = -2; ia <= 2; ia += 2) {
    for (int is = 0; is < 5; ++is) {
      const double theta = ia * kDeg, x0 = is * 0.2 - 0.37;
      constexpr int kImages = 200;
      double sx = 0, sx2 = 0, st = 0, st2 = 0;
      int m = 0;
      for (int k = 0; k < kImages; ++k) {
        make_aa_edge(img, x0, theta, blur, 2.0, &rng);
        const LineEstimate e = estimate(img.view());
        if (!e.ok) {
          ++p.failed;
          continue;
        }
        sx += e.x_p;
        sx2 += e.x_p * e.x_p;
        st += e.theta;
        st2 += e.theta * e.theta;
        ++m;
      }
      if (m < 2) continue;
      var_x += (sx2 - sx * sx / m) / (m - 1);
      var_t += (st2 - st * st / m) / (m - 1);
      ++groups;
    }
  }
  p.noise_x = std::sqrt(var_x / std::max(groups, 1));
  p.noise_theta_deg = std::sqrt(var_t / std::max(groups, 1)) / kDeg;
  return p;
}

void print_precision(const char* name, const Precision& p) {
  std::printf("%-28s %9.4f %9.4f %10.4f %10.4f %10.5f %10.4f %6d\n", name, p.shift_max, p.shift_rms, p.angle_max_deg,
              p.angle_rms_deg, p.noise_x, p.noise_theta_deg, p.failed);
}

int precision_report(double blur) {
  std::printf("precision on 128x128 anti-aliased straight edges (dark 40 | bright 200), blur %.2f px\n", blur);
  std::printf("%-28s %9s %9s %10s %10s %10s %10s %6s\n", "method", "shift_max", "shift_rms", "angle_max", "angle_rms",
              "noise_x", "noise_th", "failed");
  std::printf("%-28s %9s %9s %10s %10s %10s %10s %6s\n", "", "px", "px", "deg", "deg", "px", "deg", "");
  ScanConfig cfg{};
  cfg.isef.subpixel = SubpixelMethod::step_area;
  print_precision("isef scan (step_area)", measure_precision([&](const ImageView& v) { return isef_scan_estimate(v, cfg); }, blur));
  ScanConfig moment{};
  moment.isef.subpixel = SubpixelMethod::d1_moment;
  print_precision("isef scan (d1_moment, default)",
                  measure_precision([&](const ImageView& v) { return isef_scan_estimate(v, moment); }, blur));
#ifdef VISFORCE_HAVE_OPENCV
  print_precision("opencv sobel3 + parabola", measure_precision(sobel_scan_estimate, blur));
#else
  std::printf("(the OpenCV baseline is not built: CMake did not find OpenCV)\n");
#endif
  return 0;
}

struct PathEntry {
  double x, y, theta, s;
};

// The per-image state of the vision partition: last 9 tangents and a short path log.
struct VisionState {
  std::array<double, 9> s{};
  std::array<double, 9> theta{};
  std::array<PathEntry, 64> log{};
  int count = 0;
  double s_total = 0;
  double last_x = 0, last_y = 0;
};

double vision_step(const ImageView& img, VisionState& st, const Pose& T_abs_ee, double tool_x, double tool_y) {
  static const ScanConfig scan_cfg{};
  const ContourScan scan = scan_contour(img, scan_cfg);  // (3.18), (6.8), (6.9)
  if (!scan.ok()) return 0.0;
  ContourChainInput in;
  in.x_p = scan.tangent.x_p;
  in.theta = scan.tangent.theta;
  in.T_abs_ee = T_abs_ee;
  in.F_y_t = 30.0;
  const auto chain = contour_chain(in);  // (6.10)-(6.14)
  if (!chain) return 0.0;
  // Path log entry with arc length.
  const double ds = st.count == 0 ? 0.0 : std::hypot(chain->x_abs - st.last_x, chain->y_abs - st.last_y);
  st.s_total += ds;
  st.last_x = chain->x_abs;
  st.last_y = chain->y_abs;
  st.log[static_cast<std::size_t>(st.count % 64)] = {chain->x_abs, chain->y_abs, chain->theta_abs, st.s_total};
  const int k = st.count % 9;
  st.s[static_cast<std::size_t>(k)] = st.s_total;
  st.theta[static_cast<std::size_t>(k)] = chain->theta_abs;
  ++st.count;
  // Matching stub: nearest logged entry to the (predicted) tool position.
  int best = 0;
  double best_d = 1e300;
  const int n = st.count < 64 ? st.count : 64;
  for (int i = 0; i < n; ++i) {
    const double d = std::hypot(st.log[static_cast<std::size_t>(i)].x - tool_x, st.log[static_cast<std::size_t>(i)].y - tool_y);
    if (d < best_d) {
      best_d = d;
      best = i;
    }
  }
  // Curvature over the 9 tangents (in the real system: around the matched entry). (3.21)
  const int m = st.count < 9 ? st.count : 9;
  const auto kappa = estimate_curvature(std::span<const double>(st.s.data(), static_cast<std::size_t>(m)),
                                        std::span<const double>(st.theta.data(), static_cast<std::size_t>(m)));
  const double feedforward = kappa ? -kappa->kappa * 25.0 : 0.0;  // (6.18) with v = 25 mm/s
  return feedforward + 1e-9 * best;
}

ImageBuffer<kContourImageSide, kContourImageSide> g_contour;
ImageBuffer<kMaxProcessedSide, kMaxProcessedSide> g_relarea;

void BM_VisionStep128(benchmark::State& state) {
  make_edge(g_contour, 3.3, 0.1);
  VisionState st;
  Pose T = Pose::Identity();
  double x = 0;
  for (auto _ : state) {
    T.translation().y() += 1.0;  // the robot moves 1 mm per image
    benchmark::DoNotOptimize(x += vision_step(g_contour.view(), st, T, 0.0, T.translation().y() - 55.0));
  }
}
BENCHMARK(BM_VisionStep128);

void BM_RelativeArea256(benchmark::State& state) {
  make_edge(g_relarea, -7.0, 0.2);
  for (auto _ : state) {
    const auto r = relative_area_contour(g_relarea.view());
    const auto a = signed_areas(g_relarea.view());
    benchmark::DoNotOptimize(r.value().theta);
    benchmark::DoNotOptimize(a.value().xys_ra);
  }
}
BENCHMARK(BM_RelativeArea256);

ImageBuffer<kContourImageSide, kContourImageSide> g_noisy_edge;

void prepare_noisy_edge() {
  std::mt19937_64 rng(11);
  make_aa_edge(g_noisy_edge, 0.23, 0.0175, 0.0, 2.0, &rng);
}

void BM_IsefScan128(benchmark::State& state) {
  prepare_noisy_edge();
  ScanConfig cfg{};
  cfg.isef.subpixel = SubpixelMethod::step_area;
  for (auto _ : state) {
    const LineEstimate e = isef_scan_estimate(g_noisy_edge.view(), cfg);
    benchmark::DoNotOptimize(e.x_p);
  }
}
BENCHMARK(BM_IsefScan128);

#ifdef VISFORCE_HAVE_OPENCV
void BM_SobelParabolaScan128(benchmark::State& state) {
  prepare_noisy_edge();
  cv::setNumThreads(1);
  for (auto _ : state) {
    const LineEstimate e = sobel_scan_estimate(g_noisy_edge.view());
    benchmark::DoNotOptimize(e.x_p);
  }
}
BENCHMARK(BM_SobelParabolaScan128);
#endif

int callgrind_driver(const std::string& which, long iterations) {
  double sink = 0;
  if (which == "vision_step") {
    make_edge(g_contour, 3.3, 0.1);
    VisionState st;
    Pose T = Pose::Identity();
    for (long i = 0; i < iterations; ++i) {
      T.translation().y() += 1.0;
      sink += vision_step(g_contour.view(), st, T, 0.0, T.translation().y() - 55.0);
    }
  } else if (which == "relarea") {
    make_edge(g_relarea, -7.0, 0.2);
    for (long i = 0; i < iterations; ++i) {
      sink += relative_area_contour(g_relarea.view())->theta;
      sink += signed_areas(g_relarea.view())->xys_ra;
    }
  } else {
    std::fprintf(stderr, "unknown --callgrind target '%s' (vision_step, relarea)\n", which.c_str());
    return 2;
  }
  std::printf("%s x %ld: %g\n", which.c_str(), iterations, sink);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  std::string which;
  long iterations = 1;
  bool precision = false;
  double blur = 0.0;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--precision") == 0) precision = true;
    if (std::strncmp(argv[i], "--blur=", 7) == 0) blur = std::atof(argv[i] + 7);
    if (std::strncmp(argv[i], "--callgrind=", 12) == 0) which = argv[i] + 12;
    if (std::strncmp(argv[i], "--iterations=", 13) == 0) iterations = std::atol(argv[i] + 13);
  }
  if (precision) return precision_report(blur);
  if (!which.empty()) return callgrind_driver(which, iterations);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
