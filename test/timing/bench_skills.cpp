// Per-cycle costs of the path and skill laws: the vision-side matching and curvature (one per
// image), the control-side double-contact rotation (one per control cycle), the corner planner
// and one alignment law step.
#include <benchmark/benchmark.h>

#include <cmath>

#include "path/feedforward.hpp"
#include "path/matching.hpp"
#include "path/path_log.hpp"
#include "skills/alignment.hpp"
#include "skills/contour_following.hpp"
#include "skills/corner.hpp"

namespace {

using namespace visforce;

path::PathLog full_circle_log() {
  path::PathLog log;
  for (int i = 0; i < path::kPathLogCapacity; ++i) {
    const double phi = 1.0 * i / 100.0;
    log.append(100.0 * std::cos(phi), 100.0 * std::sin(phi), phi, i);
  }
  return log;
}

void BM_MatchAndCurvature(benchmark::State& state) {  // (6.17), (6.19), (6.21), (6.20)
  static const path::PathLog log = full_circle_log();
  const int m = static_cast<int>(state.range(0));
  double x = 100.0 * std::cos(2.5), y = 100.0 * std::sin(2.5);
  for (auto _ : state) {
    const auto match = path::match_position(log, x, y);
    const auto c = path::curvature_at(log, match->index, m);
    const double k = path::kappa_end_effector(c->fit.kappa, 30.0, 11.1, -1.0);
    benchmark::DoNotOptimize(path::rotation_feedforward(k, 25.0, -1.0));
    x += 1e-9;
  }
}
BENCHMARK(BM_MatchAndCurvature)->Arg(5)->Arg(9)->Arg(15);

void BM_ContourRotation(benchmark::State& state) {  // (6.3)-(6.6)
  const Pose T_abs_ee = make_pose(rot_z(0.3) * rot_x(3.14159265358979), Vec3(900.0, 0.0, 900.0));
  const Pose T_ee_tf = make_pose(Mat3::Identity(), Vec3(0.0, 0.0, 600.0));
  Mat3 R;
  R << 0, 1, 0, 1, 0, 0, 0, 0, -1;
  const Pose T_ee_cam = make_pose(R, Vec3(55.0, 0.0, 404.0));
  skills::ContourControlConfig cfg;
  cfg.depth_mm = -186.0;
  skills::ContourSighting seen{true, 1.5, 0.1, 40'000};
  Twist V = Twist::Zero();
  V(0) = 25.0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(skills::contour_control(cfg, V, seen, T_abs_ee, T_ee_tf, T_ee_cam, 0.01));
    V(1) += 1e-9;
  }
}
BENCHMARK(BM_ContourRotation);

void BM_CornerPlanner(benchmark::State& state) {  // Fig. 7.5, (7.5)
  skills::CornerPlanner p;
  skills::CornerPlannerInput in;
  in.tool = {0.0, 0.0, 0.0};
  for (auto _ : state) {
    benchmark::DoNotOptimize(p.step(in));
    in.tool.x += 1e-6;
  }
}
BENCHMARK(BM_CornerPlanner);

void BM_AlignmentLaw(benchmark::State& state) {  // (5.1)-(5.4)
  skills::Alignment al;
  vision::SignedAreas a;
  a.object_pixels = 12000;
  a.xs_ra = 300;
  a.ys_ra = -200;
  a.xys_ra = 150;
  for (auto _ : state) {
    benchmark::DoNotOptimize(al.step(a, 149.0, 93.0, true, 0.01, -0.004));
  }
}
BENCHMARK(BM_AlignmentLaw);

}  // namespace
BENCHMARK_MAIN();
