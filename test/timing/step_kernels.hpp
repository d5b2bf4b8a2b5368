#pragma once
// The partition steps as fixed-count kernels on representative inputs, for instruction counts
// on two machines from one source:
//   - the host, under valgrind's callgrind (test/timing/callgrind_steps.cpp, budgets in
//     instruction_budgets.json), and
//   - the Cortex-M7 under QEMU, counted with SysTick under -icount
//     (test/target/semihosting_echo.cpp, mode `steps`),
// which gives the Thumb-2 / x86-64 instruction ratio per step that docs/timing.md uses to turn
// host counts into board budgets. Built under the firmware rules: no heap, no I/O.
//
// Each kernel sets up its input, then runs the step `n` times, changing the input slightly each
// time so that nothing can be hoisted out of the loop. The cost of one step is
// (count at n + 1 − count at 1) / n: the set-up cancels.
#include <cstdint>

namespace visforce::timing {

enum class StepKernel : std::uint8_t {
  fk = 0,            ///< Kuka361::fk (A.16)-(A.17)
  kinematics,        ///< Kuka361::kinematics: FK + J_abs + J_ee
  dls_solve,         ///< twist_to_joint_velocities, well conditioned
  dls_solve_damped,  ///< ... near the wrist singularity (q5 = 0.01)
  task_twist,        ///< task_twist_to_joint_velocities: J_ee, (A.9), solve, scaling
  force_pipeline,    ///< ForcePipeline::step: bias, gravity, Butterworth, (A.15)
  safety_check,      ///< SafetySupervisor::check, nominal contour-following cycle
  stage_monitor,     ///< ControlMonitor: release, six stages, end_cycle, DegradationPolicy
  isef_scan,         ///< scan_contour on 128×128: 9 ISEF lines + TLS tangent (3.18), (6.8), (6.9)
  tangent_fit,       ///< fit_tangent on the points of one scan (6.9)
  contour_geometry,  ///< contour_chain (6.10)-(6.14)
  curvature,         ///< estimate_curvature over 9 tangents (3.21)/(6.19)
  relative_area,     ///< relative area (3.15)-(3.17) + XS/YS/XYS (A.29)-(A.31) on 256×256
  count,
};

/// The kernel's name (as in instruction_budgets.json).
const char* to_string(StepKernel k);

/// The kernel named `name`, or StepKernel::count.
StepKernel kernel_named(const char* name);

/// Runs the kernel `n` times; returns a checksum of the results (so that they are used).
double run_kernel(StepKernel k, long n);

}  // namespace visforce::timing
