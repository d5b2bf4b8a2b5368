#pragma once
// The computation of the processor-in-the-loop transport test, compiled twice from this one
// source: into the Cortex-M7 image semihosting-echo.elf (run under QEMU) and into the host
// program pil-reference. Both are built with -ffp-contract=off (see test/target/CMakeLists.txt).
//
// One record in: a raw wrench of the F/T sensor in fs (N, N·mm) and the joint angles q (rad),
// 12 little-endian doubles. One record out, 12 doubles:
//   [0..5]   the raw wrench through a 2nd-order Butterworth per axis (fs 100 Hz, fc 5 Hz), the
//            inline BiquadBank of core/butterworth.hpp: only +, −, × in a fixed order, compiled
//            in this file, so host and target must agree to the bit;
//   [6..11]  W_tf from the force pipeline (bias, tool gravity at the orientation FK(q) gives,
//            filter, (A.15)): library code as the firmware builds it (the cross build contracts
//            a·b + c into fused multiply-adds) plus sin/cos of each C library, so host and target
//            agree to a tolerance only (docs/timing.md).
#include "core/butterworth.hpp"
#include "core/frames.hpp"
#include "force/force_pipeline.hpp"
#include "robot/kuka361.hpp"

namespace visforce::pil {

inline constexpr int kInputsPerRecord = 12;
inline constexpr int kOutputsPerRecord = 12;

class ForceKernel {
 public:
  ForceKernel();
  /// Processes one record. False when the force pipeline refused it (non-finite input).
  bool step(const double* in, double* out);

 private:
  WrenchFilter filter_;
  force::ForcePipeline pipeline_;
  robot::Kuka361 robot_;
  Pose T_fs_tf_;
  bool primed_ = false;
};

}  // namespace visforce::pil
