#include "step_kernels.hpp"

#include <array>
#include <span>

#include "core/butterworth.hpp"
#include "core/frames.hpp"
#include "force/force_pipeline.hpp"
#include "robot/joint_velocity.hpp"
#include "robot/kuka361.hpp"
#include "rt/stage_monitor.hpp"
#include "safety/supervisor.hpp"
#include "synthetic_images.hpp"
#include "vision/contour_geometry.hpp"
#include "vision/contour_scanner.hpp"
#include "vision/curvature.hpp"
#include "vision/relative_area.hpp"

namespace visforce::timing {
namespace {

const char* const kNames[] = {
    "fk",           "kinematics", "dls_solve",        "dls_solve_damped", "task_twist", "force_pipeline",
    "safety_check", "stage_monitor", "isef_scan",     "tangent_fit",      "contour_geometry", "curvature",
    "relative_area",
};
static_assert(sizeof kNames / sizeof kNames[0] == static_cast<std::size_t>(StepKernel::count));

bool same(const char* a, const char* b) {
  for (; *a && *a == *b; ++a, ++b) {
  }
  return *a == *b;
}

JointVec pose_q() {
  JointVec q;
  q << 0.3, 0.4, 1.0, -0.2, 0.6, 0.5;
  return q;
}

vision::ImageBuffer<vision::kContourImageSide, vision::kContourImageSide> g_image;
vision::ImageBuffer<vision::kMaxProcessedSide, vision::kMaxProcessedSide> g_large_image;

double kinematics_kernels(StepKernel k, long n) {
  const robot::Kuka361 model;
  JointVec q = pose_q();
  Twist V;
  V << 10, -5, 2, 0.01, 0.02, 0.05;
  double acc = 0.0;
  switch (k) {
    case StepKernel::fk:
      for (long i = 0; i < n; ++i, q(0) += 1e-6) acc += model.fk(q).translation().x();
      break;
    case StepKernel::kinematics:
      for (long i = 0; i < n; ++i, q(0) += 1e-6) acc += model.kinematics(q).J_ee(0, 0);
      break;
    case StepKernel::dls_solve:
    case StepKernel::dls_solve_damped: {
      if (k == StepKernel::dls_solve_damped) q(4) = 0.01;
      const Mat6 J = model.jacobian_ee(q);
      for (long i = 0; i < n; ++i, V(0) += 1e-6) {
        acc += robot::twist_to_joint_velocities(J, V, JointVec::Ones()).qdot(0);
      }
      break;
    }
    default: {  // task_twist
      const Pose T_ee_tf = planar_pose(0, 0, 0.3, 120);
      V << 25, 0.4, 0, 0, 0, 0.05;
      for (long i = 0; i < n; ++i, q(0) += 1e-7) {
        acc += robot::task_twist_to_joint_velocities(model, q, T_ee_tf, V, JointVec::Ones()).qdot(0);
      }
      break;
    }
  }
  return acc;
}

double force_kernel(long n) {
  force::ForceCalibration cal;
  cal.tool = {1.2, Vec3(0, 0, 60)};
  force::ForcePipeline pipe(cal, *butterworth_lowpass2(100.0, 2.5));
  Wrench raw;
  raw << 1, 2, 20, 100, -50, 3;
  const Mat3 R = rot_x(3.0);
  const Pose T_fs_tf = planar_pose(0, 0, 0.5, 150);
  double acc = 0.0;
  for (long i = 0; i < n; ++i, raw(2) += 1e-3) acc += pipe.step(raw, R, T_fs_tf)->W_tf(2);
  return acc;
}

double safety_kernel(long n) {
  safety::SafetySupervisor sup;
  safety::TaskLimits limits;
  limits.vision.required = true;
  limits.contact.required = true;
  sup.set_task_limits(limits, 0);
  safety::SafetyInputs in;
  in.ft.sequence = 1;
  in.ft.status = hal::schunk::SchunkStatus::ok;
  in.ft.age_us = 9'000;
  in.ft.W_fs_raw = Wrench::Constant(12.0);
  in.ft.W_fs = Wrench::Constant(10.0);
  in.W_tf << 0, 30, 0, 0, 0, 0;
  in.q = pose_q();
  in.qdot = in.qdot_cmd = JointVec::Constant(0.05);
  in.V_tf_cmd << 25, 0, 0, 0, 0, 0.1;
  in.vision = {true, 50'000};
  double acc = 0.0;
  for (long i = 0; i < n; ++i) {
    in.cycle = static_cast<std::uint64_t>(i);
    in.now_us = i * 10'000;
    const safety::SafetyVerdict v = sup.check(in);
    acc += v.speed_scale + (v.tripped ? 1e6 : 0.0);
  }
  return acc;
}

double monitor_kernel(long n) {
  rt::ControlMonitor monitor(rt::kControlBudget);
  rt::DegradationPolicy policy;
  double acc = 0.0;
  for (long i = 0; i < n; ++i) {
    const TimeUs t = i * 10'000;
    monitor.release(t);
    monitor.begin_cycle(t);
    TimeUs now = t;
    for (std::size_t s = 0; s < rt::ControlMonitor::kStages; ++s) {
      now += 10 + static_cast<TimeUs>(s) + i % 7;
      monitor.end_stage(static_cast<rt::ControlStage>(s), now);
    }
    const rt::CycleReport r = monitor.end_cycle(now);
    acc += static_cast<double>(policy.update(r.overrun, r.cycle).consecutive_overruns) + r.duration_us;
  }
  return acc;
}

double vision_kernels(StepKernel k, long n) {
  using namespace vision;
  make_edge(g_image, 3.3, 0.1);
  const ScanConfig cfg{};
  double acc = 0.0;
  switch (k) {
    case StepKernel::isef_scan:
      for (long i = 0; i < n; ++i) acc += scan_contour(g_image.view(), cfg).tangent.theta;
      break;
    case StepKernel::tangent_fit: {
      ContourScan scan = scan_contour(g_image.view(), cfg);
      for (long i = 0; i < n; ++i) {
        scan.points[0].a += 1e-9;
        fit_tangent(scan, cfg);
        acc += scan.tangent.theta;
      }
      break;
    }
    case StepKernel::contour_geometry: {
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
      break;
    }
    case StepKernel::relative_area:
      make_edge(g_large_image, -7.0, 0.2);
      for (long i = 0; i < n; ++i) {
        acc += relative_area_contour(g_large_image.view())->theta;
        acc += signed_areas(g_large_image.view())->xys_ra;
      }
      break;
    default: {  // curvature: nine tangents 1 mm apart on a circle of radius 100 mm, θ = s / 100
      std::array<double, 9> s{};
      std::array<double, 9> theta{};
      for (std::size_t j = 0; j < s.size(); ++j) {
        s[j] = static_cast<double>(j);
        theta[j] = s[j] / 100.0;
      }
      for (long i = 0; i < n; ++i) {
        theta[0] += 1e-9;
        const auto kappa = estimate_curvature(std::span<const double>(s), std::span<const double>(theta));
        acc += kappa ? kappa->kappa : 0.0;
      }
      break;
    }
  }
  return acc;
}

}  // namespace

const char* to_string(StepKernel k) {
  const auto i = static_cast<std::size_t>(k);
  return i < static_cast<std::size_t>(StepKernel::count) ? kNames[i] : "unknown_step_kernel";
}

StepKernel kernel_named(const char* name) {
  for (std::size_t i = 0; i < static_cast<std::size_t>(StepKernel::count); ++i) {
    if (same(name, kNames[i])) return static_cast<StepKernel>(i);
  }
  return StepKernel::count;
}

double run_kernel(StepKernel k, long n) {
  switch (k) {
    case StepKernel::fk:
    case StepKernel::kinematics:
    case StepKernel::dls_solve:
    case StepKernel::dls_solve_damped:
    case StepKernel::task_twist: return kinematics_kernels(k, n);
    case StepKernel::force_pipeline: return force_kernel(n);
    case StepKernel::safety_check: return safety_kernel(n);
    case StepKernel::stage_monitor: return monitor_kernel(n);
    case StepKernel::isef_scan:
    case StepKernel::tangent_fit:
    case StepKernel::contour_geometry:
    case StepKernel::curvature:
    case StepKernel::relative_area: return vision_kernels(k, n);
    case StepKernel::count: break;
  }
  return 0.0;
}

}  // namespace visforce::timing
