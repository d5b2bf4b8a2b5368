#include "tff/task_spec.hpp"

#include <cmath>

namespace visforce::tff {

const char* to_string(Axis a) {
  switch (a) {
    case Axis::x: return "x";
    case Axis::y: return "y";
    case Axis::z: return "z";
    case Axis::thx: return "θx";
    case Axis::thy: return "θy";
    case Axis::thz: return "θz";
  }
  return "?";
}

const char* to_ascii(Axis a) {
  switch (a) {
    case Axis::x: return "x";
    case Axis::y: return "y";
    case Axis::z: return "z";
    case Axis::thx: return "thx";
    case Axis::thy: return "thy";
    case Axis::thz: return "thz";
  }
  return "?";
}

const char* to_string(ControlType t) {
  switch (t) {
    case ControlType::velocity: return "velocity";
    case ControlType::force: return "force";
    case ControlType::vision: return "vision";
    case ControlType::tracking: return "tracking";
  }
  return "?";
}

const char* to_string(TrackingSource s) {
  switch (s) {
    case TrackingSource::forces: return "forces";
    case TrackingSource::velocities: return "velocities";
    case TrackingSource::moment: return "moment";
  }
  return "?";
}

const char* to_string(Subject s) {
  switch (s) {
    case Subject::force: return "force";
    case Subject::feature_distance: return "feature distance";
    case Subject::feature_angle: return "feature angle";
    case Subject::relative_distance: return "relative distance";
    case Subject::elapsed_time: return "time";
  }
  return "?";
}

const char* to_string(Comparator c) {
  switch (c) {
    case Comparator::greater: return ">";
    case Comparator::less: return "<";
    case Comparator::greater_equal: return ">=";
    case Comparator::less_equal: return "<=";
  }
  return "?";
}

const char* to_string(TaskFrameRelation r) {
  switch (r) {
    case TaskFrameRelation::fixed: return "fixed";
    case TaskFrameRelation::variable: return "variable";
    case TaskFrameRelation::variable_visual_servoing: return "variable - visual servoing";
  }
  return "?";
}

const char* to_string(SpecError e) {
  switch (e) {
    case SpecError::ok: return "ok";
    case SpecError::not_finite: return "not_finite";
    case SpecError::gain_not_positive: return "gain_not_positive";
    case SpecError::compliance_not_positive: return "compliance_not_positive";
    case SpecError::limit_not_positive: return "limit_not_positive";
    case SpecError::feature_axis_mismatch: return "feature_axis_mismatch";
    case SpecError::tracking_axis_mismatch: return "tracking_axis_mismatch";
    case SpecError::tracking_needs_force: return "tracking_needs_force";
    case SpecError::tracking_ambiguous_force: return "tracking_ambiguous_force";
    case SpecError::shared_needs_force: return "shared_needs_force";
    case SpecError::condition_axis_mismatch: return "condition_axis_mismatch";
  }
  return "unknown";
}

double default_compliance(Axis a) {
  return is_polar(a) ? kDefaultPolarCompliance : kDefaultAxialCompliance;
}

DirectionSpec velocity_direction(double setpoint) {
  DirectionSpec d;
  d.type = ControlType::velocity;
  d.velocity = setpoint;
  return d;
}

DirectionSpec force_direction(Axis a, double setpoint, double gain, double compliance) {
  DirectionSpec d;
  d.type = ControlType::force;
  d.force.setpoint = setpoint;
  d.force.gain = gain;
  d.force.compliance = compliance > 0.0 ? compliance : default_compliance(a);
  return d;
}

DirectionSpec vision_direction(Axis a, double setpoint, bool in_camera_frame, double gain) {
  DirectionSpec d;
  d.type = ControlType::vision;
  d.vision.feature = is_polar(a) ? VisionFeature::angle : VisionFeature::distance;
  d.vision.in_camera_frame = in_camera_frame;
  d.vision.setpoint = setpoint;
  d.vision.gain = gain;
  return d;
}

DirectionSpec tracking_direction(TrackingSource source, double gain) {
  DirectionSpec d;
  d.type = ControlType::tracking;
  d.tracking.source = source;
  d.tracking.gain = gain;
  return d;
}

DirectionSpec with_vision(DirectionSpec d, Axis a, double setpoint, bool in_camera_frame,
                          double gain) {
  d.shared_vision = true;
  d.vision.feature = is_polar(a) ? VisionFeature::angle : VisionFeature::distance;
  d.vision.in_camera_frame = in_camera_frame;
  d.vision.setpoint = setpoint;
  d.vision.gain = gain;
  return d;
}

DirectionSpec with_feedforward(DirectionSpec d) {
  d.feedforward = true;
  return d;
}

DirectionForm form_of(const DirectionSpec& d) {
  switch (d.type) {
    case ControlType::velocity:
      return d.feedforward ? DirectionForm::velocity_feedforward : DirectionForm::plain;
    case ControlType::force:
      if (d.shared_vision) {
        return d.feedforward ? DirectionForm::force_vision_feedforward
                             : DirectionForm::force_vision;
      }
      return d.feedforward ? DirectionForm::force_feedforward : DirectionForm::plain;
    case ControlType::vision:
      return d.feedforward ? DirectionForm::vision_feedforward : DirectionForm::plain;
    case ControlType::tracking:
      return d.feedforward ? DirectionForm::tracking_feedforward : DirectionForm::plain;
  }
  return DirectionForm::plain;
}

const char* form_label(DirectionForm f, Axis a) {
  const bool p = is_polar(a);
  switch (f) {
    case DirectionForm::plain: return "";
    case DirectionForm::force_vision: return p ? "p1" : "a1";
    case DirectionForm::force_feedforward: return p ? "p2" : "a2";
    case DirectionForm::tracking_feedforward: return p ? "p3" : "a3";
    case DirectionForm::vision_feedforward: return "vs+ff";
    case DirectionForm::velocity_feedforward: return "v+ff";
    case DirectionForm::force_vision_feedforward: return p ? "p1+ff" : "a1+ff";
  }
  return "";
}

bool Comparison::operator==(const Comparison& o) const {
  return connective == o.connective && subject == o.subject && axis == o.axis &&
         in_camera_frame == o.in_camera_frame && op == o.op && value == o.value;
}

bool Condition::operator==(const Condition& o) const {
  if (count != o.count) return false;
  for (int i = 0; i < count; ++i) {
    if (!(items[i] == o.items[i])) return false;
  }
  return true;
}

bool SubtaskSpec::operator==(const SubtaskSpec& o) const {
  if (!(kind == o.kind && title == o.title && task_index == o.task_index &&
        relation == o.relation && skill == o.skill && until == o.until &&
        abort_if == o.abort_if && timeout_s == o.timeout_s)) {
    return false;
  }
  for (int i = 0; i < kAxisCount; ++i) {
    if (!(dir[i] == o.dir[i])) return false;
  }
  return true;
}

bool Program::operator==(const Program& o) const {
  if (subtask_count != o.subtask_count || task_count != o.task_count) return false;
  for (int i = 0; i < subtask_count; ++i) {
    if (!(subtasks[i] == o.subtasks[i])) return false;
  }
  for (int i = 0; i < task_count; ++i) {
    if (!(tasks[i] == o.tasks[i])) return false;
  }
  return true;
}

namespace {

bool finite_all(const DirectionSpec& d) {
  return std::isfinite(d.velocity) && std::isfinite(d.force.setpoint) &&
         std::isfinite(d.force.gain) && std::isfinite(d.force.compliance) &&
         std::isfinite(d.vision.setpoint) && std::isfinite(d.vision.gain) &&
         std::isfinite(d.tracking.gain) && std::isfinite(d.tracking.min_speed) &&
         std::isfinite(d.tracking.min_force);
}

bool is_force_controlled(const DirectionSpec& d) { return d.type == ControlType::force; }

SpecError check_vision(Axis a, const VisionTerm& v) {
  if (!(v.gain > 0.0)) return SpecError::gain_not_positive;
  const bool polar_feature = v.feature == VisionFeature::angle;
  if (polar_feature != is_polar(a)) return SpecError::feature_axis_mismatch;
  return SpecError::ok;
}

// Resolves the normal (force) and remaining axis of a tracking direction on axis `a`.
SpecError resolve_tracking(const SubtaskSpec& s, Axis a, TrackingTerm& t) {
  // Candidates: the two axial axes other than the axis of `a`.
  const int k = index(a) % 3;
  const Axis c1 = axis_from_index((k + 1) % 3);
  const Axis c2 = axis_from_index((k + 2) % 3);
  const bool f1 = is_force_controlled(s.direction(c1));
  const bool f2 = is_force_controlled(s.direction(c2));
  if (!f1 && !f2) return SpecError::tracking_needs_force;
  if (f1 && f2) return SpecError::tracking_ambiguous_force;
  t.normal = f1 ? c1 : c2;
  t.tangent = f1 ? c2 : c1;
  return SpecError::ok;
}

SpecError check_direction(SubtaskSpec& s, Axis a) {
  DirectionSpec& d = s.direction(a);
  if (!finite_all(d)) return SpecError::not_finite;
  switch (d.type) {
    case ControlType::velocity:
      break;
    case ControlType::force:
      if (!(d.force.gain > 0.0)) return SpecError::gain_not_positive;
      if (!(d.force.compliance > 0.0)) return SpecError::compliance_not_positive;
      break;
    case ControlType::vision:
      if (SpecError e = check_vision(a, d.vision); e != SpecError::ok) return e;
      break;
    case ControlType::tracking: {
      if (!(d.tracking.gain > 0.0)) return SpecError::gain_not_positive;
      if (!(d.tracking.min_speed > 0.0) || !(d.tracking.min_force > 0.0)) {
        return SpecError::limit_not_positive;
      }
      const bool polar_source = d.tracking.source != TrackingSource::moment;
      if (polar_source != is_polar(a)) return SpecError::tracking_axis_mismatch;
      if (SpecError e = resolve_tracking(s, a, d.tracking); e != SpecError::ok) return e;
      break;
    }
  }
  if (d.shared_vision) {
    if (d.type != ControlType::force) return SpecError::shared_needs_force;
    if (SpecError e = check_vision(a, d.vision); e != SpecError::ok) return e;
  }
  return SpecError::ok;
}

SpecError check_comparison(const Comparison& c) {
  if (!std::isfinite(c.value)) return SpecError::not_finite;
  if (c.subject == Subject::feature_distance && is_polar(c.axis)) {
    return SpecError::condition_axis_mismatch;
  }
  if (c.subject == Subject::feature_angle && is_axial(c.axis)) {
    return SpecError::condition_axis_mismatch;
  }
  return SpecError::ok;
}

}  // namespace

SpecCheck validate(SubtaskSpec& s) {
  SpecCheck r;
  for (Axis a : kAllAxes) {
    if (SpecError e = check_direction(s, a); e != SpecError::ok) {
      r.error = e;
      r.axis = a;
      return r;
    }
  }
  const Condition* clauses[2] = {&s.until, &s.abort_if};
  for (int c = 0; c < 2; ++c) {
    for (int i = 0; i < clauses[c]->count; ++i) {
      if (SpecError e = check_comparison(clauses[c]->items[i]); e != SpecError::ok) {
        r.error = e;
        r.axis = clauses[c]->items[i].axis;
        r.comparison = i;
        r.in_abort = c == 1;
        return r;
      }
    }
  }
  if (!std::isfinite(s.timeout_s)) {
    r.error = SpecError::not_finite;
  } else if (s.timeout_s < 0.0) {
    r.error = SpecError::limit_not_positive;
  }
  return r;
}

}  // namespace visforce::tff
