#include "safety/supervisor.hpp"

#include <cmath>
#include <limits>

namespace visforce::safety {
namespace {

using hal::schunk::SchunkStatus;

constexpr double kInf = std::numeric_limits<double>::infinity();
/// Commanded joint velocities come out of a uniform scaling to qdot_max; allow rounding.
constexpr double kCommandTolerance = 1e-9;

TripRecord make(TripReason reason, const char* what, int axis, double value, double limit) {
  TripRecord r;
  r.reason = reason;
  r.what = what;
  r.axis = static_cast<std::int8_t>(axis);
  r.value = value;
  r.limit = limit;
  return r;
}

/// A limit in [0, ceiling]: NaN or negative becomes 0 (trips on anything), too high the ceiling.
double clamp_limit(double limit, double ceiling) {
  if (!(limit > 0.0)) return 0.0;
  return limit < ceiling ? limit : ceiling;
}

/// The first non-finite component, or -1.
template <class V>
int first_non_finite(const V& v) {
  for (int i = 0; i < v.size(); ++i) {
    if (!std::isfinite(v(i))) return i;
  }
  return -1;
}

/// Driver statuses that mean the measurement itself cannot be trusted (as opposed to a lost or
/// late reply, which the sample age covers, and bus-off, which has its own reason).
bool ft_fault(SchunkStatus s) {
  switch (s) {
    case SchunkStatus::sensor_error:
    case SchunkStatus::saturated:
    case SchunkStatus::gauge_stuck:
    case SchunkStatus::startup_timeout:
    case SchunkStatus::calibration_rejected:
    case SchunkStatus::unsupported_units:
    case SchunkStatus::invalid_calibration: return true;
    default: return false;
  }
}

int lowest_bit(std::uint8_t mask) {
  for (int i = 0; i < 8; ++i) {
    if (mask & (1u << i)) return i;
  }
  return -1;
}

}  // namespace

const char* to_string(VisionStaleAction a) {
  switch (a) {
    case VisionStaleAction::hold: return "hold";
    case VisionStaleAction::slow_down: return "slow_down";
    case VisionStaleAction::stop: return "stop";
  }
  return "unknown_vision_stale_action";
}

const char* to_string(VisionUse v) {
  switch (v) {
    case VisionUse::not_required: return "not_required";
    case VisionUse::use: return "use";
    case VisionUse::hold: return "hold";
    case VisionUse::slow_down: return "slow_down";
    case VisionUse::stop: return "stop";
  }
  return "unknown_vision_use";
}

SafetySupervisor::SafetySupervisor(const SupervisorConfig& config) : config_(config) {
  // The ceilings may be lowered, never raised (nor made meaningless).
  config_.force_ceiling_n = clamp_limit(config_.force_ceiling_n, kForceCeilingN);
  config_.torque_ceiling_nmm = clamp_limit(config_.torque_ceiling_nmm, kTorqueCeilingNmm);
  set_task_limits(TaskLimits{}, 0);
}

void SafetySupervisor::set_task_limits(const TaskLimits& limits, TimeUs now) {
  task_ = limits;
  task_.max_force_n = clamp_limit(limits.max_force_n, config_.force_ceiling_n);
  task_.max_torque_nmm = clamp_limit(limits.max_torque_nmm, config_.torque_ceiling_nmm);
  task_.max_linear_speed_mm_s =
      clamp_limit(limits.max_linear_speed_mm_s, config_.linear_speed_ceiling_mm_s);
  task_.max_angular_speed_rad_s =
      clamp_limit(limits.max_angular_speed_rad_s, config_.angular_speed_ceiling_rad_s);
  // slow_down needs a factor in (0, 1]; anything else holds.
  if (!(task_.vision.slow_scale > 0.0)) task_.vision.slow_scale = 0.0;
  if (task_.vision.slow_scale > 1.0) task_.vision.slow_scale = 1.0;
  if (task_.vision.max_age_us < 0) task_.vision.max_age_us = 0;
  if (!(task_.contact.min_force_n >= 0.0)) task_.contact.min_force_n = 0.0;
  last_contact_us_ = now;
  vision_stale_ = false;
  vision_stale_since_us_ = now;
}

VisionUse SafetySupervisor::judge_vision(const VisionInput& v) const {
  const VisionPolicy& p = task_.vision;
  if (!p.required) return VisionUse::not_required;
  if (v.have && v.age_us >= 0 && v.age_us <= p.max_age_us) return VisionUse::use;
  switch (p.action) {
    case VisionStaleAction::hold: return VisionUse::hold;
    case VisionStaleAction::slow_down: return VisionUse::slow_down;
    case VisionStaleAction::stop: return VisionUse::stop;
  }
  return VisionUse::stop;
}

double SafetySupervisor::speed_scale(VisionUse v) const {
  switch (v) {
    case VisionUse::not_required:
    case VisionUse::use: return 1.0;
    case VisionUse::slow_down: return task_.vision.slow_scale;
    case VisionUse::hold:
    case VisionUse::stop: return 0.0;
  }
  return 0.0;
}

bool SafetySupervisor::contact(const Wrench& W_tf) const {
  const double f = W_tf.head<3>().norm();
  return std::isfinite(f) && f >= task_.contact.min_force_n;
}

TripRecord SafetySupervisor::evaluate(const SafetyInputs& in, TimeUs last_contact_us,
                                      TimeUs stale_since_us, VisionUse vision) const {
  const hal::schunk::FtSample& ft = in.ft;
  const bool have_ft = ft.sequence != 0;

  // Platform first: these make every measurement below meaningless.
  if (in.watchdog_expired) return make(TripReason::watchdog, "watchdog expired", -1, 1.0, 0.0);
  if (in.drives_tripped) return make(TripReason::drive_stop, "drives tripped", -1, 1.0, 0.0);
  if (in.timing_safe_stop) {
    return make(TripReason::timing_overrun, "consecutive cycle overruns", -1, 1.0, 0.0);
  }
  if (in.can_state == hal::CanBusState::bus_off || ft.status == SchunkStatus::bus_off) {
    return make(TripReason::can_bus_off, "CAN bus state", -1,
                static_cast<double>(static_cast<int>(hal::CanBusState::bus_off)), 0.0);
  }
  if (in.encoder_status != hal::HalStatus::ok) {
    return make(TripReason::encoder_fault, hal::to_string(in.encoder_status), -1,
                static_cast<double>(static_cast<int>(in.encoder_status)), 0.0);
  }
  if (in.analog_status != hal::HalStatus::ok) {
    return make(TripReason::analog_fault, hal::to_string(in.analog_status), -1,
                static_cast<double>(static_cast<int>(in.analog_status)), 0.0);
  }

  // Anything non-finite, measured or commanded.
  struct Named {
    const char* what;
    int index;
    double value;
  };
  const auto nf = [](const char* what, const auto& v) {
    const int i = first_non_finite(v);
    return Named{what, i, i >= 0 ? v(i) : 0.0};
  };
  const Named finite_checks[] = {
      nf("q rad", in.q),
      nf("qdot rad/s", in.qdot),
      nf("W_tf N,Nmm", in.W_tf),
      nf("V_tf_cmd mm/s,rad/s", in.V_tf_cmd),
      nf("qdot_cmd rad/s", in.qdot_cmd),
      have_ft ? nf("W_fs_raw N,Nmm", ft.W_fs_raw) : Named{"", -1, 0.0},
      have_ft ? nf("W_fs N,Nmm", ft.W_fs) : Named{"", -1, 0.0},
  };
  for (const Named& n : finite_checks) {
    if (n.index >= 0) return make(TripReason::non_finite, n.what, n.index, n.value, 0.0);
  }

  // The force/torque sensor.
  if (ft_fault(ft.status)) {
    TripRecord r = make(TripReason::ft_sensor_fault, hal::schunk::to_string(ft.status), -1,
                        static_cast<double>(static_cast<int>(ft.status)), 0.0);
    if (ft.status == SchunkStatus::saturated) {
      const int axis = lowest_bit(ft.saturated_axes);
      if (axis >= 0) {
        r.axis = static_cast<std::int8_t>(axis);
        r.value = ft.W_fs_raw(axis);
      } else if (lowest_bit(ft.clipped_gauges) >= 0) {
        r.axis = static_cast<std::int8_t>(lowest_bit(ft.clipped_gauges));
        r.value = ft.gauges.gauges[static_cast<std::size_t>(r.axis)];
      }
    } else if (ft.status == SchunkStatus::sensor_error) {
      r.value = ft.gauges.status;
    }
    return r;
  }
  if (!have_ft) {
    return make(TripReason::ft_sample_stale, "F/T sample age us (no sample)", -1, kInf,
                static_cast<double>(config_.max_ft_age_us));
  }
  if (ft.age_us > config_.max_ft_age_us || ft.age_us < 0) {
    return make(TripReason::ft_sample_stale, "F/T sample age us", -1,
                static_cast<double>(ft.age_us), static_cast<double>(config_.max_ft_age_us));
  }
  for (int i = 0; i < 6; ++i) {
    const double limit = i < 3 ? config_.force_ceiling_n : config_.torque_ceiling_nmm;
    if (std::fabs(ft.W_fs_raw(i)) > limit) {
      return make(TripReason::sensor_overload, i < 3 ? "W_fs_raw N" : "W_fs_raw Nmm", i,
                  ft.W_fs_raw(i), limit);
    }
  }

  // The contact wrench against the task's limits, filtered and unfiltered: the control loop's
  // 2nd-order Butterworth (2.5 Hz in most scenarios) delays a rising force by its group delay
  // √2/(2π·f_c) ≈ 90 ms, i.e. 90 N late on an impact rising at 1000 N/s; the unfiltered
  // reading carries only the sensor noise (peaks of about 10 N, §3.4), far below the limits.
  const double f = in.W_tf.head<3>().norm();
  if (f > task_.max_force_n) return make(TripReason::contact_force, "|F_tf| N", -1, f, task_.max_force_n);
  const double f_u = in.W_tf_unfiltered.head<3>().norm();
  if (f_u > task_.max_force_n) {
    return make(TripReason::contact_force, "|F_tf| N (unfiltered)", -1, f_u, task_.max_force_n);
  }
  const double m = in.W_tf.tail<3>().norm();
  if (m > task_.max_torque_nmm) {
    return make(TripReason::contact_torque, "|M_tf| Nmm", -1, m, task_.max_torque_nmm);
  }
  const double m_u = in.W_tf_unfiltered.tail<3>().norm();
  if (m_u > task_.max_torque_nmm) {
    return make(TripReason::contact_torque, "|M_tf| Nmm (unfiltered)", -1, m_u, task_.max_torque_nmm);
  }

  // Joints.
  const robot::JointLimits& jl = config_.joints;
  for (int i = 0; i < 6; ++i) {
    const double q = in.q(i);
    const double lo = jl.q_min(i);
    const double hi = jl.q_max(i);
    if (q < lo - config_.joint_margin_rad) {
      return make(TripReason::joint_position, "q rad", i, q, lo - config_.joint_margin_rad);
    }
    if (q > hi + config_.joint_margin_rad) {
      return make(TripReason::joint_position, "q rad", i, q, hi + config_.joint_margin_rad);
    }
    if ((q < lo && in.qdot_cmd(i) < 0.0) || (q > hi && in.qdot_cmd(i) > 0.0)) {
      return make(TripReason::joint_position, "q rad (commanded further out)", i, q, q < lo ? lo : hi);
    }
  }
  for (int i = 0; i < 6; ++i) {
    const double limit = jl.qdot_max(i) * (1.0 + kCommandTolerance);
    if (std::fabs(in.qdot_cmd(i)) > limit) {
      return make(TripReason::joint_velocity, "qdot_cmd rad/s", i, in.qdot_cmd(i), jl.qdot_max(i));
    }
  }
  for (int i = 0; i < 6; ++i) {
    const double limit = jl.qdot_max(i) * config_.measured_velocity_factor;
    if (std::fabs(in.qdot(i)) > limit) {
      return make(TripReason::joint_velocity, "qdot rad/s", i, in.qdot(i), limit);
    }
  }

  // Task-frame speed of the command.
  const double v = in.V_tf_cmd.head<3>().norm();
  if (v > task_.max_linear_speed_mm_s) {
    return make(TripReason::task_speed_linear, "|v_tf_cmd| mm/s", -1, v, task_.max_linear_speed_mm_s);
  }
  const double w = in.V_tf_cmd.tail<3>().norm();
  if (w > task_.max_angular_speed_rad_s) {
    return make(TripReason::task_speed_angular, "|w_tf_cmd| rad/s", -1, w,
                task_.max_angular_speed_rad_s);
  }

  // The skill's policies.
  const VisionPolicy& vp = task_.vision;
  if (vision == VisionUse::stop) {
    return make(TripReason::vision_stale, in.vision.have ? "vision age us" : "vision age us (no result)",
                -1, in.vision.have ? static_cast<double>(in.vision.age_us) : kInf,
                static_cast<double>(vp.max_age_us));
  }
  if ((vision == VisionUse::hold || vision == VisionUse::slow_down) && vp.stop_age_us > 0 &&
      in.now_us - stale_since_us > vp.stop_age_us) {
    return make(TripReason::vision_stale, "vision stale for us", -1,
                static_cast<double>(in.now_us - stale_since_us), static_cast<double>(vp.stop_age_us));
  }
  if (vp.end_condition_reads_vision && vp.end_condition_blind_us > 0 &&
      in.vision.measured_age_us > vp.end_condition_blind_us) {
    return make(TripReason::vision_stale, "end condition unseen for us", -1,
                static_cast<double>(in.vision.measured_age_us), static_cast<double>(vp.end_condition_blind_us));
  }
  const ContactPolicy& cp = task_.contact;
  if (cp.required && in.now_us - last_contact_us > cp.lost_after_us) {
    return make(TripReason::contact_lost, "no contact for us", -1,
                static_cast<double>(in.now_us - last_contact_us), static_cast<double>(cp.lost_after_us));
  }
  return TripRecord{};
}

SafetyVerdict SafetySupervisor::check(const SafetyInputs& in) {
  ++stats_.checks;
  SafetyVerdict v;
  v.in_contact = contact(in.W_tf);
  if (v.in_contact || !task_.contact.required) last_contact_us_ = in.now_us;
  v.vision = judge_vision(in.vision);
  const bool stale = v.vision == VisionUse::hold || v.vision == VisionUse::slow_down ||
                     v.vision == VisionUse::stop;
  if (stale && !vision_stale_) vision_stale_since_us_ = in.now_us;
  vision_stale_ = stale;
  if (stale) ++stats_.vision_not_used;

  if (!tripped()) {
    TripRecord r = evaluate(in, last_contact_us_, vision_stale_since_us_, v.vision);
    if (r.reason != TripReason::none) {
      r.cycle = in.cycle;
      r.time_us = in.now_us;
      trip_ = r;
      v.new_trip = true;
      ++stats_.trips;
      ++stats_.by_reason[static_cast<int>(r.reason)];
    }
  }
  v.tripped = tripped();
  v.trip = trip_;
  v.speed_scale = v.tripped ? 0.0 : speed_scale(v.vision);
  return v;
}

ResetResult SafetySupervisor::reset(const SafetyInputs& in) {
  ResetResult res;
  // Fresh timers: contact and vision get their full grace again after a reset.
  const VisionUse vision = judge_vision(in.vision);
  TripRecord r = evaluate(in, in.now_us, in.now_us, vision);
  if (r.reason != TripReason::none) {
    r.cycle = in.cycle;
    r.time_us = in.now_us;
    res.blocking = r;
    ++stats_.refused_resets;
    return res;
  }
  trip_ = TripRecord{};
  last_contact_us_ = in.now_us;
  vision_stale_ = false;
  vision_stale_since_us_ = in.now_us;
  ++stats_.resets;
  res.ok = true;
  return res;
}

}  // namespace visforce::safety
