#pragma once
// The vision partition's copy of the recent control states (PoseSample, one per control cycle)
// and the state at an image's exposure time (§6.4.3: the contour is measured relative to the
// camera pose at the moment the image was taken, not when it is processed).
//
// Between two samples the joint values, wrench and twist are interpolated linearly and the
// pose is recomputed by forward kinematics of the interpolated joints (the firmware model);
// the task-frame relation is interpolated by translation and quaternion slerp; the discrete
// fields (subtask, skill, phase) come from the nearer sample.

#include <cstdint>

#include "partitions/messages.hpp"
#include "robot/kuka361.hpp"

namespace visforce::partitions {

class PoseHistory {
 public:
  /// Appends a sample; samples must come in time order (older or equal ones are ignored).
  void push(const PoseSample& s);
  void clear() { count_ = 0; }
  int size() const { return count_; }
  bool empty() const { return count_ == 0; }
  /// The newest sample (only when !empty()).
  const PoseSample& newest() const { return at(count_ - 1); }
  const PoseSample& oldest() const { return at(0); }

  /// The state at time t: interpolated between the samples around it; the newest sample when
  /// t lies after it by at most `max_extrapolation_us`. False when t is outside that range.
  bool at_time(TimeUs t, const robot::Kuka361& robot, PoseSample& out,
               TimeUs max_extrapolation_us = 20'000) const;

 private:
  const PoseSample& at(int i) const { return samples_[(head_ + i) % kPoseHistory]; }

  PoseSample samples_[kPoseHistory];
  int head_ = 0;   // index of the oldest sample
  int count_ = 0;
};

}  // namespace visforce::partitions
