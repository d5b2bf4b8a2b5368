#include "partitions/pose_history.hpp"

#include <Eigen/Geometry>

namespace visforce::partitions {

void PoseHistory::push(const PoseSample& s) {
  if (count_ > 0 && s.t_us <= newest().t_us) return;
  if (count_ < kPoseHistory) {
    samples_[(head_ + count_) % kPoseHistory] = s;
    ++count_;
  } else {
    samples_[head_] = s;
    head_ = (head_ + 1) % kPoseHistory;
  }
}

bool PoseHistory::at_time(TimeUs t, const robot::Kuka361& robot, PoseSample& out,
                          TimeUs max_extrapolation_us) const {
  if (count_ == 0 || t < oldest().t_us) return false;
  if (t >= newest().t_us) {
    if (t - newest().t_us > max_extrapolation_us) return false;
    out = newest();
    out.t_us = t;
    return true;
  }
  // The first sample after t (binary search over the time-ordered ring).
  int lo = 0, hi = count_ - 1;  // at(lo).t <= t < at(hi).t
  while (hi - lo > 1) {
    const int mid = (lo + hi) / 2;
    if (at(mid).t_us <= t) {
      lo = mid;
    } else {
      hi = mid;
    }
  }
  const PoseSample& a = at(lo);
  const PoseSample& b = at(hi);
  const double w = static_cast<double>(t - a.t_us) / static_cast<double>(b.t_us - a.t_us);
  out = w < 0.5 ? a : b;
  out.t_us = t;
  out.q = a.q + w * (b.q - a.q);
  out.T_abs_ee = robot.fk(out.q);
  out.W_tf = a.W_tf + w * (b.W_tf - a.W_tf);
  out.V_tf_cmd = a.V_tf_cmd + w * (b.V_tf_cmd - a.V_tf_cmd);
  const Eigen::Quaterniond qa(a.T_ee_tf.linear());
  const Eigen::Quaterniond qb(b.T_ee_tf.linear());
  out.T_ee_tf.linear() = qa.slerp(w, qb).toRotationMatrix();
  out.T_ee_tf.translation() = a.T_ee_tf.translation() + w * (b.T_ee_tf.translation() - a.T_ee_tf.translation());
  return true;
}

}  // namespace visforce::partitions
