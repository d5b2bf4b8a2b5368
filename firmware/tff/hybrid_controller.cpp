#include "tff/hybrid_controller.hpp"

#include <cmath>

namespace visforce::tff {

// (3.11)
Result<double> tracking_error_from_forces(double F_t, double F_n, bool cyclic, double min_force) {
  if (!std::isfinite(F_t) || !std::isfinite(F_n)) return Status::invalid_argument;
  if (!(std::fabs(F_n) >= min_force)) return Status::ill_conditioned;
  const double a = std::atan(-F_t / F_n);
  return cyclic ? a : -a;
}

// (3.12)
Result<double> tracking_error_from_velocities(double v_t, double v_n, bool cyclic,
                                              double min_speed) {
  if (!std::isfinite(v_t) || !std::isfinite(v_n)) return Status::invalid_argument;
  if (!(std::fabs(v_t) >= min_speed)) return Status::ill_conditioned;
  const double a = std::atan(v_n / v_t);
  return cyclic ? a : -a;
}

// (4.6)
Result<double> tracking_error_from_moment(double M_k, double F_n, bool cyclic, double min_force) {
  if (!std::isfinite(M_k) || !std::isfinite(F_n)) return Status::invalid_argument;
  if (!(std::fabs(F_n) >= min_force)) return Status::ill_conditioned;
  const double d = -M_k / F_n;
  return cyclic ? d : -d;
}

// (3.4)
double tangent_feedforward(double v_tangent, double contour_angle) {
  return v_tangent * std::tan(contour_angle);
}

// (3.8)
double curvature_feedforward(double v_tangent, double curvature) {
  return curvature * v_tangent;
}

namespace {

// Vision law of Table 3.1; returns the term, sets flags when the feature cannot be used.
double vision_term(const VisionTerm& v, const FeatureInput& f, const ControllerSettings& cfg,
                   DirectionRecord& rec) {
  if (!f.valid) {
    rec.flags |= kFeatureInvalid;
    return 0.0;
  }
  if (f.age_us > cfg.max_feature_age_us || f.age_us < 0) {
    rec.flags |= kFeatureStale;
    return 0.0;
  }
  if (!std::isfinite(f.value)) {
    rec.flags |= kInputNotFinite;
    return 0.0;
  }
  rec.vision_error = v.setpoint - f.value;
  return v.gain * rec.vision_error;  // Table 3.1
}

double force_term(const ForceTerm& t, double measured, DirectionRecord& rec) {
  if (!std::isfinite(measured)) {
    rec.flags |= kInputNotFinite;
    return 0.0;
  }
  rec.force_error = measured - t.setpoint;
  return t.gain * t.compliance * rec.force_error;  // Table 3.1
}

// (6.7)
double tracking_term(Axis a, const TrackingTerm& t, const TaskInputs& in, DirectionRecord& rec) {
  Result<double> delta = Status::invalid_argument;
  const int n = index(t.normal);
  const int tg = index(t.tangent);
  if (is_polar(a)) {
    const bool cyclic = is_cyclic(t.tangent, t.normal, a);
    if (t.source == TrackingSource::forces) {
      delta = tracking_error_from_forces(in.W_tf[tg], in.W_tf[n], cyclic, t.min_force);
    } else {
      delta = tracking_error_from_velocities(in.V_tf_cmd_prev[tg], in.V_tf_cmd_prev[n], cyclic,
                                             t.min_speed);
    }
  } else {
    // The moment about the remaining axis over the normal force.
    const bool cyclic = is_cyclic(t.tangent, t.normal, a);
    delta = tracking_error_from_moment(in.W_tf[index(polar_of(t.tangent))], in.W_tf[n], cyclic,
                                       t.min_force);
  }
  if (!delta.ok()) {
    rec.flags |= delta.error() == Status::ill_conditioned ? kTrackingIllConditioned
                                                          : kInputNotFinite;
    return 0.0;
  }
  rec.tracking_error = delta.value();
  return t.gain * rec.tracking_error;
}

}  // namespace

// (4.1)-(4.5), (4.7)
ControllerOutput compute_command(const SubtaskSpec& s, const TaskInputs& in,
                                 const ControllerSettings& settings) {
  ControllerOutput out;
  for (Axis a : kAllAxes) {
    const int i = index(a);
    const DirectionSpec& d = s.dir[i];
    DirectionRecord& rec = out.dir[i];
    rec.type = d.type;
    rec.form = form_of(d);
    switch (d.type) {
      case ControlType::velocity:
        rec.velocity_term = d.velocity;  // Table 3.1
        break;
      case ControlType::force:
        rec.force_term = force_term(d.force, in.W_tf[i], rec);
        if (d.shared_vision) {
          rec.vision_term = vision_term(d.vision, in.feature[i], settings, rec);  // a1/p1
        }
        break;
      case ControlType::vision:
        rec.vision_term = vision_term(d.vision, in.feature[i], settings, rec);
        break;
      case ControlType::tracking:
        rec.tracking_term = tracking_term(a, d.tracking, in, rec);
        break;
    }
    if (d.feedforward) {
      // a2/p2, a3/p3, vs+ff, v+ff: the feedforward signal adds to the feedback terms.
      const double ff = in.feedforward[i];
      if (!in.feedforward_valid[i]) {
        rec.flags |= kFeedforwardInvalid;
      } else if (!std::isfinite(ff)) {
        rec.flags |= kInputNotFinite;
      } else {
        rec.feedforward_term = ff;
      }
    }
    rec.command = rec.velocity_term + rec.force_term + rec.vision_term + rec.tracking_term +
                  rec.feedforward_term;
    out.V_tf_cmd[i] = rec.command;
    out.flags |= rec.flags;
  }
  return out;
}

}  // namespace visforce::tff
