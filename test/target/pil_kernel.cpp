#include "pil_kernel.hpp"

namespace visforce::pil {

ForceKernel::ForceKernel() : T_fs_tf_(planar_pose(0.0, 0.0, 0.0, 150.0)) {
  const BiquadCoefficients c = butterworth_lowpass2(100.0, 5.0).value();
  filter_.set_coefficients(c);
  force::ForceCalibration cal;
  cal.bias_fs << 0.8, -1.1, 2.3, 40.0, -25.0, 6.0;
  cal.tool.mass_kg = 1.2;
  cal.tool.com_fs = Vec3(0.0, 0.0, 60.0);
  pipeline_ = force::ForcePipeline(cal, c);
}

bool ForceKernel::step(const double* in, double* out) {
  Wrench W_raw_fs;
  JointVec q;
  for (int i = 0; i < 6; ++i) {
    W_raw_fs(i) = in[i];
    q(i) = in[6 + i];
  }
  if (!primed_) {
    filter_.reset_to(W_raw_fs);
    primed_ = true;
  }
  const Wrench& filtered = filter_.step(W_raw_fs);
  const Pose T_abs_ee = robot_.fk(q);  // the sensor sits on the flange: R_abs_fs = R_abs_ee
  const auto sample = pipeline_.step(W_raw_fs, T_abs_ee.linear(), T_fs_tf_);
  for (int i = 0; i < 6; ++i) {
    out[i] = filtered(i);
    out[6 + i] = sample ? sample->W_tf(i) : 0.0;
  }
  return sample.ok();
}

}  // namespace visforce::pil
