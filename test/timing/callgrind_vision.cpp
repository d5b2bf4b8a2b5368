// Fixed-count driver for instruction counts of the vision partition's stages under callgrind
// (tools/scripts/callgrind_budget.py runs it with N+1 and 1 iterations and takes the difference):
//   callgrind_vision isef_scan|fit|geometry|curvature N
// Kernels, on the 128×128 contour image of §6 (a slanted anti-aliased edge):
//   isef_scan   scan_contour: 9 ISEF scan lines with the tracking window and the TLS tangent
//               (3.18), (6.8), (6.9)
//   fit         fit_tangent alone on the points of one scan (6.9)
//   geometry    contour_chain: pinhole, contour frame, tool offset, abs, compliance (6.10)-(6.14)
//   curvature   estimate_curvature over 9 logged tangents (3.21)/(6.19)
// The whole §6 step and relative area are in bench_vision --callgrind=vision_step|relarea.
#include <array>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <span>

#include "synthetic_images.hpp"
#include "vision/contour_geometry.hpp"
#include "vision/contour_scanner.hpp"
#include "vision/curvature.hpp"

namespace {

using namespace visforce;
using namespace visforce::vision;

ImageBuffer<kContourImageSide, kContourImageSide> g_image;

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: callgrind_vision isef_scan|fit|geometry|curvature N\n");
    return 2;
  }
  const char* kernel = argv[1];
  const long n = std::atol(argv[2]);
  timing::make_edge(g_image, 3.3, 0.1);
  const ScanConfig cfg{};
  double acc = 0.0;
  if (std::strcmp(kernel, "isef_scan") == 0) {
    for (long i = 0; i < n; ++i) acc += scan_contour(g_image.view(), cfg).tangent.theta;
  } else if (std::strcmp(kernel, "fit") == 0) {
    ContourScan scan = scan_contour(g_image.view(), cfg);
    for (long i = 0; i < n; ++i) {
      scan.points[0].a += 1e-9;  // a new input each time
      fit_tangent(scan, cfg);
      acc += scan.tangent.theta;
    }
  } else if (std::strcmp(kernel, "geometry") == 0) {
    const ContourScan scan = scan_contour(g_image.view(), cfg);
    ContourChainInput in;
    in.x_p = scan.tangent.x_p;
    in.theta = scan.tangent.theta;
    in.F_y_t = 30.0;
    for (long i = 0; i < n; ++i) {
      in.T_abs_ee.translation().y() += 1.0;  // the robot moves 1 mm per image
      const auto out = contour_chain(in);
      acc += out ? out->x_abs : 0.0;
    }
  } else if (std::strcmp(kernel, "curvature") == 0) {
    // Nine tangents 1 mm apart on a circle of radius 100 mm: θ = s / 100.
    std::array<double, 9> s{};
    std::array<double, 9> theta{};
    for (std::size_t k = 0; k < s.size(); ++k) {
      s[k] = static_cast<double>(k);
      theta[k] = s[k] / 100.0;
    }
    for (long i = 0; i < n; ++i) {
      theta[0] += 1e-9;
      const auto kappa = estimate_curvature(std::span<const double>(s), std::span<const double>(theta));
      acc += kappa ? kappa->kappa : 0.0;
    }
  } else {
    std::fprintf(stderr, "unknown kernel %s\n", kernel);
    return 2;
  }
  std::printf("%s x %ld: checksum %.6g\n", kernel, n, acc);
  return 0;
}
