#include "robot/kuka361.hpp"

#include <cmath>

namespace visforce::robot {

namespace {

using Frame34 = Eigen::Matrix<double, 3, 4>;  // [R | t]

struct StepTrig {
  double ct, st;  // cos, sin of θ
};

detail::DhConstants make_dh_constants() {
  detail::DhConstants k;
  for (int i = 0; i < kDhSteps; ++i) {
    k.cos_alpha[i] = std::cos(kKuka361Dh[i].alpha);
    k.sin_alpha[i] = std::sin(kKuka361Dh[i].alpha);
    k.cos_offset[i] = std::cos(kKuka361Dh[i].theta_offset);
    k.sin_offset[i] = std::sin(kKuka361Dh[i].theta_offset);
  }
  return k;
}

// θ_i = f·q + offset, by angle addition from one sin/cos per joint.
std::array<StepTrig, kDhSteps> step_trig(const detail::DhConstants& k, const JointVec& q_dh) {
  std::array<double, kJoints> cq{}, sq{};
  for (int j = 0; j < kJoints; ++j) {
    cq[j] = std::cos(q_dh[j]);
    sq[j] = std::sin(q_dh[j]);
  }
  std::array<StepTrig, kDhSteps> out{};
  for (int i = 0; i < kDhSteps; ++i) {
    const int j = kKuka361Dh[i].joint;
    const double c = cq[j], s = kKuka361Dh[i].joint_factor * sq[j];
    out[i] = {c * k.cos_offset[i] - s * k.sin_offset[i], s * k.cos_offset[i] + c * k.sin_offset[i]};
  }
  return out;
}

// M ← M · (A.16) for step i, column by column (about 40 flops).
void apply_dh_step(Frame34& M, const detail::DhConstants& k, int i, const StepTrig& th) {
  const double ca = k.cos_alpha[i], sa = k.sin_alpha[i];
  const Vec3 r2 = M.col(2);
  const Vec3 u = th.ct * M.col(0) + th.st * M.col(1);
  const Vec3 w = -th.st * M.col(0) + th.ct * M.col(1);
  M.col(3) += kKuka361Dh[i].a * u + kKuka361Dh[i].d * r2;
  M.col(0) = u;
  M.col(1) = ca * w + sa * r2;
  M.col(2) = -sa * w + ca * r2;
}

Pose to_pose(const Frame34& M) {
  Pose T = Pose::Identity();
  T.matrix().topRows<3>() = M;
  return T;
}

}  // namespace

JointLimits kuka361_default_limits() {
  JointLimits l;
  l.q_max << 2.6, 1.2, 2.0, 2.6, 2.6, 6.1;
  l.q_min = -l.q_max;
  l.qdot_max = JointVec::Constant(1.0);
  l.qddot_max << 3.0, 3.0, 3.0, 6.0, 6.0, 6.0;
  return l;
}

int first_joint_out_of_range(const JointVec& q, const JointLimits& limits) {
  for (int j = 0; j < kJoints; ++j) {
    if (!(q[j] >= limits.q_min[j] && q[j] <= limits.q_max[j])) return j;  // NaN fails too
  }
  return -1;
}

Kuka361::Kuka361(const JointSigns& signs) : signs_(signs), trig_(make_dh_constants()) {}

JointVec Kuka361::dh_joints(const JointVec& q) const {
  JointVec q_dh;
  for (int j = 0; j < kJoints; ++j) q_dh[j] = signs_[j] * q[j];
  return q_dh;
}

Pose Kuka361::fk(const JointVec& q) const {
  const auto th = step_trig(trig_, dh_joints(q));
  Frame34 M = Frame34::Identity();
  for (int i = 0; i < kDhSteps; ++i) apply_dh_step(M, trig_, i, th[i]);
  return to_pose(M);
}

void Kuka361::dh_frames(const JointVec& q, DhFrames& T_abs_i) const {
  const auto th = step_trig(trig_, dh_joints(q));
  Frame34 M = Frame34::Identity();
  T_abs_i[0] = Pose::Identity();
  for (int i = 0; i < kDhSteps; ++i) {
    apply_dh_step(M, trig_, i, th[i]);
    T_abs_i[i + 1] = to_pose(M);
  }
}

Kinematics Kuka361::kinematics(const JointVec& q) const {
  // One forward pass (A.16)-(A.17); only each step's axis z and origin o are kept.
  const auto th = step_trig(trig_, dh_joints(q));
  Frame34 M = Frame34::Identity();
  std::array<Vec3, kDhSteps> z, o;
  for (int i = 0; i < kDhSteps; ++i) {
    z[i] = M.col(2);
    o[i] = M.col(3);
    apply_dh_step(M, trig_, i, th[i]);
  }
  Kinematics k;
  k.T_abs_ee = to_pose(M);
  const Vec3 p_ee = M.col(3);
  // Revolute step i turns about z of frame i-1 through its origin; d(θ_i)/d(q_j) = f_i · s_j.
  // Joint 5 drives two steps (5a with +q5, 5b with -q5), so its column is the sum of both.
  k.J_abs.setZero();
  for (int i = 0; i < kDhSteps; ++i) {
    const int j = kKuka361Dh[i].joint;
    const double gain = kKuka361Dh[i].joint_factor * signs_[j];
    k.J_abs.block<3, 1>(0, j) += gain * z[i].cross(p_ee - o[i]);
    k.J_abs.block<3, 1>(3, j) += gain * z[i];
  }
  // J_ee = diag(Rᵀ, Rᵀ)·J_abs, R = R_abs_ee.
  const Mat3 Rt = M.leftCols<3>().transpose();
  k.J_ee.topRows<3>().noalias() = Rt * k.J_abs.topRows<3>();
  k.J_ee.bottomRows<3>().noalias() = Rt * k.J_abs.bottomRows<3>();
  return k;
}

Mat6 Kuka361::jacobian_abs(const JointVec& q) const { return kinematics(q).J_abs; }

Mat6 Kuka361::jacobian_ee(const JointVec& q) const { return kinematics(q).J_ee; }

}  // namespace visforce::robot
