#pragma once
// Force processing of one control cycle (book §3.4, §3.3.2): from the raw wrench of the F/T
// sensor to the contact wrench in the task frame.
//
//   raw W_fs → − bias → − tool weight (current orientation) → Butterworth per axis
//            → force screw transform to the task frame → W_tf
//
// Conventions. Every wrench is [F; M] in N and N·mm, moments about the origin of the frame it is
// expressed in. The sensor reports the load applied to its tool side: the tool's weight plus
// whatever the environment does to the tool. After bias and gravity compensation what is left is
// the contact wrench of the environment on the tool (the book's "from environment onto the
// robot", the sign the force control laws of Table 3.1 use).
//
// The stages are free functions on plain data so that tests, the emulator and calibration tools
// can use them one by one; ForcePipeline strings them together with the filter state.

#include <cstdint>

#include "core/butterworth.hpp"
#include "core/frames.hpp"
#include "core/status.hpp"
#include "core/types.hpp"

namespace visforce::force {

/// Standard gravity (m/s²).
inline constexpr double kStandardGravity = 9.80665;

/// What hangs below the sensor: its mass and centre of mass (from the sensor calibration).
struct ToolLoad {
  double mass_kg = 0.0;
  Vec3 com_fs = Vec3::Zero();  ///< centre of mass in fs (mm)
};

/// Calibration of the force processing; plain data.
struct ForceCalibration {
  /// Sensor offset in fs (N, N·mm): the reading with no load at all, gravity removed.
  Wrench bias_fs = Wrench::Zero();
  ToolLoad tool;
  /// Gravitational acceleration in abs (m/s²); abs z points up for the KUKA361.
  Vec3 gravity_abs = Vec3(0.0, 0.0, -kStandardGravity);
};

/// The load the tool's weight puts on the sensor, in fs, for the sensor orientation R_abs_fs:
/// F = m · R_abs_fsᵀ · g_abs, M = c × F.
Wrench tool_gravity_wrench_fs(const ToolLoad& tool, const Mat3& R_abs_fs, const Vec3& gravity_abs);

/// Sensor offset from one reading at rest and without contact: the reading minus the tool's
/// weight at that orientation, so that the weight is not counted twice later.
Wrench bias_from_rest(const Wrench& W_raw_fs, const Mat3& R_abs_fs, const ToolLoad& tool,
                      const Vec3& gravity_abs);

/// Contact wrench in fs: W_raw − bias − tool weight at R_abs_fs.
Wrench compensate(const Wrench& W_raw_fs, const ForceCalibration& cal, const Mat3& R_abs_fs);

/// The contact wrench re-expressed in the task frame, moments about its origin. (A.15)
Wrench wrench_in_task_frame(const Pose& T_fs_tf, const Wrench& W_fs);

/// Mean of bias_from_rest() over several rest readings (any orientations).
class BiasEstimator {
 public:
  void add(const Wrench& W_raw_fs, const Mat3& R_abs_fs, const ToolLoad& tool,
           const Vec3& gravity_abs);
  std::uint32_t count() const { return count_; }
  /// The mean; Status::not_ready before the first sample.
  Result<Wrench> bias() const;
  void reset();

 private:
  Wrench sum_ = Wrench::Zero();
  std::uint32_t count_ = 0;
};

/// One processed sample.
struct ForceSample {
  Wrench W_fs_contact;   ///< after bias and gravity compensation, unfiltered (fs)
  Wrench W_fs_filtered;  ///< filtered (fs)
  Wrench W_tf;           ///< filtered, in the task frame: the measured wrench of Table 3.1
};

/// The stages with the filter state. Filtering happens in fs, before the transform, so that a
/// task frame that moves relative to the sensor (variable T_ee_tf) does not disturb the filter.
class ForcePipeline {
 public:
  ForcePipeline() = default;
  ForcePipeline(const ForceCalibration& cal, const BiquadCoefficients& filter)
      : cal_(cal), filter_(filter) {}

  const ForceCalibration& calibration() const { return cal_; }
  void set_calibration(const ForceCalibration& cal) { cal_ = cal; }

  /// New filter coefficients without a jump in the filtered output.
  void set_filter(const BiquadCoefficients& c) { filter_.retune(c); }
  const BiquadCoefficients& filter_coefficients() const { return filter_.coefficients(); }

  /// Takes the bias from a rest reading (no contact) and restarts the filter.
  void tare(const Wrench& W_raw_fs, const Mat3& R_abs_fs);

  /// Processes one raw reading. R_abs_fs: the sensor orientation now (R_abs_ee · R_ee_fs);
  /// T_fs_tf: the task frame in fs (T_fs_ee · T_ee_tf). The first sample after construction,
  /// tare() or restart() initialises the filter on itself (no start-up transient).
  /// Status::invalid_argument for a non-finite reading; the state is then left untouched.
  Result<ForceSample> step(const Wrench& W_raw_fs, const Mat3& R_abs_fs, const Pose& T_fs_tf);

  /// The next step() re-initialises the filter on its input.
  void restart() { primed_ = false; }

 private:
  ForceCalibration cal_{};
  WrenchFilter filter_{};
  bool primed_ = false;
};

}  // namespace visforce::force
