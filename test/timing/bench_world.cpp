// The emulator's world: renderer frames, contact steps, joint servo steps, F/T noise samples.
// The whole emulator has to run hundreds of times faster than real time (docs/emulator.md).
#include <benchmark/benchmark.h>

#include <cmath>
#include <vector>

#include "plant/contact.hpp"
#include "plant/joint_servo.hpp"
#include "sensors/camera_renderer.hpp"
#include "sensors/ft_noise.hpp"

namespace visforce::emu {
namespace {

// The §6 view: XC77 200 mm above the E.1 plate's top face, the edge through the image.
void render_contour(benchmark::State& state, int w, int h, bool walls) {
  const CameraIntrinsics cam = sony_xc77();
  static const Workpiece plate = sine_plate_e1();
  PlanarScene scene(200.0, walls);
  scene.add(plate, Pose::Identity());
  CameraRenderer r(cam);
  const ImageWindow win = ImageWindow::centred(cam, w, h);
  std::vector<std::uint8_t> img(static_cast<std::size_t>(w * h));
  double x = 0.0;
  for (auto _ : state) {
    // Follow the edge: the optical axis over the path point at x, 200 mm above the top face.
    const double y = 75.0 * std::sin(2.0 * 3.141592653589793 * x / 300.0) + 12.5;
    r.render(scene, make_pose(rot_z(0.3), Vec3(x, y, 230.0)), win, img.data(), w);
    benchmark::DoNotOptimize(img.data());
    x += 1.0;
    if (x > 300.0) x = 0.0;
  }
}
void BM_Render128(benchmark::State& s) { render_contour(s, 128, 128, false); }
void BM_Render128Walls(benchmark::State& s) { render_contour(s, 128, 128, true); }
void BM_Render64x128(benchmark::State& s) { render_contour(s, 64, 128, false); }
void BM_Render256(benchmark::State& s) { render_contour(s, 256, 256, false); }
BENCHMARK(BM_Render128);
BENCHMARK(BM_Render128Walls);
BENCHMARK(BM_Render64x128);
BENCHMARK(BM_Render256);

// §5: a 256 × 256 view of the rectangle marker.
void BM_Render256Rectangle(benchmark::State& state) {
  const CameraIntrinsics cam = sony_xc77();
  static const Workpiece marker = rectangle_marker();
  PlanarScene scene;
  scene.add(marker, Pose::Identity());
  CameraRenderer r(cam);
  const ImageWindow win = ImageWindow::centred(cam, 256, 256);
  std::vector<std::uint8_t> img(256 * 256);
  for (auto _ : state) {
    r.render(scene, make_pose(rot_x(0.1), Vec3(2.0, -1.0, 400.0)), win, img.data(), 256);
    benchmark::DoNotOptimize(img.data());
  }
}
BENCHMARK(BM_Render256Rectangle);

void BM_LateralContactStepSine(benchmark::State& state) {
  static const Workpiece plate = sine_plate_e1();
  LateralContact c(plate.outline, 12.5, 0.09, 0.3);
  double x = 0.0;
  for (auto _ : state) {
    // 25 mm/s at 1 kHz, 2.7 mm into the edge.
    const double y = 75.0 * std::sin(2.0 * 3.141592653589793 * x / 300.0) - 2.7;
    benchmark::DoNotOptimize(c.step(Vec2(x, y)));
    x += 0.025;
    if (x > 300.0) x = 0.0;
  }
}
BENCHMARK(BM_LateralContactStepSine);

void BM_PrismContactStepCorner(benchmark::State& state) {
  static const Workpiece block = corner_block();
  PrismContact c(block, Pose::Identity(), ToolParams{});
  double x = 0.0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(c.step(make_pose(Mat3::Identity(), Vec3(x, -10.0, 10.0))));
    x += 0.025;
    if (x > 190.0) x = 0.0;
  }
}
BENCHMARK(BM_PrismContactStepCorner);

void BM_DoorContactStep(benchmark::State& state) {
  static const DoorSurface door = DoorSurface::car_door();
  DoorContact c(door, Pose::Identity(), ToolParams{});
  double s = 0.0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(c.step(make_pose(rot_x(0.002), Vec3(30.0, s, -0.3))));
    s += 0.01;
    if (s > 300.0) s = 0.0;
  }
}
BENCHMARK(BM_DoorContactStep);

void BM_JointServoTenMilliseconds(benchmark::State& state) {
  JointServo servo;  // 2 kHz: 20 integration steps per call
  double k = 0.0;
  for (auto _ : state) {
    servo.command(JointVec::Constant(0.05 * std::sin(k)));
    servo.advance(0.01);
    benchmark::DoNotOptimize(servo.q());
    k += 0.01;
  }
}
BENCHMARK(BM_JointServoTenMilliseconds);

void BM_FtNoiseSample(benchmark::State& state) {
  FtNoise n;
  TimeUs t = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(n.sample(t));
    t += 10000;
  }
}
BENCHMARK(BM_FtNoiseSample);

}  // namespace
}  // namespace visforce::emu

BENCHMARK_MAIN();
