#include "force/force_pipeline.hpp"

namespace visforce::force {

Wrench tool_gravity_wrench_fs(const ToolLoad& tool, const Mat3& R_abs_fs, const Vec3& gravity_abs) {
  const Vec3 F_fs = tool.mass_kg * (R_abs_fs.transpose() * gravity_abs);
  Wrench W;
  W.head<3>() = F_fs;
  W.tail<3>() = tool.com_fs.cross(F_fs);
  return W;
}

Wrench bias_from_rest(const Wrench& W_raw_fs, const Mat3& R_abs_fs, const ToolLoad& tool,
                      const Vec3& gravity_abs) {
  return W_raw_fs - tool_gravity_wrench_fs(tool, R_abs_fs, gravity_abs);
}

Wrench compensate(const Wrench& W_raw_fs, const ForceCalibration& cal, const Mat3& R_abs_fs) {
  return W_raw_fs - cal.bias_fs - tool_gravity_wrench_fs(cal.tool, R_abs_fs, cal.gravity_abs);
}

// (A.15)
Wrench wrench_in_task_frame(const Pose& T_fs_tf, const Wrench& W_fs) {
  return transform_wrench(T_fs_tf.inverse(), W_fs);
}

void BiasEstimator::add(const Wrench& W_raw_fs, const Mat3& R_abs_fs, const ToolLoad& tool,
                        const Vec3& gravity_abs) {
  sum_ += bias_from_rest(W_raw_fs, R_abs_fs, tool, gravity_abs);
  ++count_;
}

Result<Wrench> BiasEstimator::bias() const {
  if (count_ == 0) return Status::not_ready;
  return Wrench(sum_ / static_cast<double>(count_));
}

void BiasEstimator::reset() {
  sum_.setZero();
  count_ = 0;
}

void ForcePipeline::tare(const Wrench& W_raw_fs, const Mat3& R_abs_fs) {
  cal_.bias_fs = bias_from_rest(W_raw_fs, R_abs_fs, cal_.tool, cal_.gravity_abs);
  primed_ = false;
}

Result<ForceSample> ForcePipeline::step(const Wrench& W_raw_fs, const Mat3& R_abs_fs,
                                        const Pose& T_fs_tf) {
  if (!W_raw_fs.allFinite() || !R_abs_fs.allFinite() || !T_fs_tf.matrix().allFinite()) {
    return Status::invalid_argument;
  }
  ForceSample s;
  s.W_fs_contact = compensate(W_raw_fs, cal_, R_abs_fs);
  if (!primed_) {
    filter_.reset_to(s.W_fs_contact);
    primed_ = true;
  }
  s.W_fs_filtered = filter_.step(s.W_fs_contact);
  s.W_tf = wrench_in_task_frame(T_fs_tf, s.W_fs_filtered);
  return s;
}

}  // namespace visforce::force
