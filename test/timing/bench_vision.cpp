// Timing of the vision partition's image work.
//   BM_VisionStep128: one vision step of §6 on a 128×128 image: 9 ISEF scan lines with the
//     tracking window, the TLS tangent (6.9), the contour chain (6.10)–(6.14), curvature over
//     9 tangents (3.21) and a matching stub (nearest entry of a 64-entry path log, (6.18)).
//   BM_RelativeArea256: relative area (3.15)–(3.17) and XS/YS/XYS (A.29)–(A.31) on 256×256.
// The book's TI C40 needed 10–15 ms per image for the first (Appendix D).
//
// Instruction counts: `bench_vision --callgrind=vision_step|relarea --iterations=N` runs the
// step N times without the benchmark library, for valgrind --tool=callgrind (see docs/vision.md).
#include <benchmark/benchmark.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include "vision/contour_geometry.hpp"
#include "vision/contour_scanner.hpp"
#include "vision/curvature.hpp"
#include "vision/image.hpp"
#include "vision/relative_area.hpp"

#include "synthetic_images.hpp"

namespace {

using namespace visforce;
using namespace visforce::vision;

using timing::make_edge;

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
  for (int i = 1; i < argc; ++i) {
    if (std::strncmp(argv[i], "--callgrind=", 12) == 0) which = argv[i] + 12;
    if (std::strncmp(argv[i], "--iterations=", 13) == 0) iterations = std::atol(argv[i] + 13);
  }
  if (!which.empty()) return callgrind_driver(which, iterations);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
