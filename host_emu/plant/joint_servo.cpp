#include "plant/joint_servo.hpp"

#include <cmath>
#include <stdexcept>

namespace visforce::emu {

JointServo::JointServo(const JointServoParams& params, const JointVec& q0) : p_(params) {
  if (!(p_.step_s > 0.0) || p_.step_s > 0.001) {
    throw std::invalid_argument("JointServo: step must be in (0, 1 ms] (at least 1 kHz)");
  }
  if (!(p_.time_constant_s >= 0.0) || !(p_.delay_s >= 0.0)) {
    throw std::invalid_argument("JointServo: time constant and delay must be >= 0");
  }
  if ((p_.velocity_limit.array() <= 0.0).any() || (p_.acceleration_limit.array() <= 0.0).any() ||
      (p_.backlash.array() < 0.0).any()) {
    throw std::invalid_argument("JointServo: limits must be > 0 and backlash >= 0");
  }
  reset(q0);
}

void JointServo::reset(const JointVec& q0) {
  q_motor_ = q0;
  q_link_ = q0;
  v_.setZero();
  v_link_.setZero();
  u_.setZero();
  t_ = 0.0;
  head_ = 0;
  count_ = 0;
}

void JointServo::command(const JointVec& qd_cmd) {
  // A command issued at the same instant as the newest pending one replaces it.
  if (count_ > 0) {
    Entry& last = ring_[static_cast<std::size_t>((head_ + count_ - 1) % kDelayCapacity)];
    if (last.t == t_) {
      last.v = qd_cmd;
      return;
    }
  }
  if (count_ == kDelayCapacity) {  // full: the oldest pending command takes effect now
    u_ = ring_[static_cast<std::size_t>(head_)].v;
    head_ = (head_ + 1) % kDelayCapacity;
    --count_;
  }
  ring_[static_cast<std::size_t>((head_ + count_) % kDelayCapacity)] = Entry{t_, qd_cmd};
  ++count_;
}

void JointServo::advance(double dt_s) {
  if (!(dt_s > 0.0)) return;
  const double h = p_.step_s;
  const double n_full = std::floor(dt_s / h + 1e-9);
  const long n = static_cast<long>(n_full);
  for (long i = 0; i < n; ++i) step(h);
  const double rest = dt_s - n_full * h;
  if (rest > 1e-12) step(rest);
}

void JointServo::step(double h) {
  // Commands issued at or before t - delay act now (evaluated at the start of the step).
  while (count_ > 0 && ring_[static_cast<std::size_t>(head_)].t <= t_ - p_.delay_s + 1e-12) {
    u_ = ring_[static_cast<std::size_t>(head_)].v;
    head_ = (head_ + 1) % kDelayCapacity;
    --count_;
  }
  const double alpha = p_.time_constant_s > 0.0 ? 1.0 - std::exp(-h / p_.time_constant_s) : 1.0;
  const JointVec u = u_.cwiseMax(-p_.velocity_limit).cwiseMin(p_.velocity_limit);
  const double tau = p_.time_constant_s;
  for (int j = 0; j < 6; ++j) {
    const double dv_max = p_.acceleration_limit(j) * h;
    const double dv_lag = alpha * (u(j) - v_(j));
    if (std::abs(dv_lag) <= dv_max) {
      // The lag's exact response to a constant input over the step, and its exact integral.
      q_motor_(j) += u(j) * h + (v_(j) - u(j)) * tau * alpha;
      v_(j) += dv_lag;
    } else {
      // Acceleration-limited: a linear ramp, integrated exactly by the trapezoid.
      const double v_new = v_(j) + std::copysign(dv_max, dv_lag);
      q_motor_(j) += 0.5 * (v_(j) + v_new) * h;
      v_(j) = v_new;
    }
  }
  const JointVec q_link_old = q_link_;
  for (int j = 0; j < 6; ++j) {
    const double half = 0.5 * p_.backlash(j);
    const double gap = q_motor_(j) - q_link_(j);
    if (gap > half) {
      q_link_(j) = q_motor_(j) - half;
    } else if (gap < -half) {
      q_link_(j) = q_motor_(j) + half;
    }
  }
  v_link_ = (q_link_ - q_link_old) / h;
  t_ += h;
}

}  // namespace visforce::emu
