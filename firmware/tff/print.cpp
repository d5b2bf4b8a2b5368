#include "tff/print.hpp"

namespace visforce::tff {

namespace {

const char* axis_name(Axis a, const PrintOptions& o) { return o.ascii ? to_ascii(a) : to_string(a); }

void put_quantity(TextSink& out, double v, const char* unit) {
  out.put_number(v);
  out.put(' ');
  out.put(unit);
}

void put_gain(TextSink& out, double gain) {
  out.put(" gain ");
  out.put_number(gain);
  out.put("/s");
}

void put_vision(TextSink& out, Axis a, const VisionTerm& v) {
  out.put(v.feature == VisionFeature::angle ? "feature angle " : "feature distance ");
  if (v.in_camera_frame) out.put("in camera frame ");
  put_quantity(out, v.setpoint, is_polar(a) ? "rad" : "mm");
  put_gain(out, v.gain);
}

void put_indent(TextSink& out, const PrintOptions& o, int level) {
  for (int i = 0; i < o.indent * level; ++i) out.put(' ');
}

void put_subject(TextSink& out, const Comparison& c, const PrintOptions& o) {
  switch (c.subject) {
    case Subject::force:
      out.put(axis_name(c.axis, o));
      out.put(" force");
      return;
    case Subject::feature_distance:
    case Subject::feature_angle:
      out.put(axis_name(c.axis, o));
      out.put(c.subject == Subject::feature_angle ? " feature angle" : " feature distance");
      if (c.in_camera_frame) out.put(" in camera frame");
      return;
    case Subject::relative_distance: out.put("relative distance"); return;
    case Subject::elapsed_time: out.put("time"); return;
  }
}

const char* subject_unit(const Comparison& c) {
  switch (c.subject) {
    case Subject::force: return is_polar(c.axis) ? "Nmm" : "N";
    case Subject::feature_distance: return "mm";
    case Subject::feature_angle: return "rad";
    case Subject::relative_distance: return "mm";
    case Subject::elapsed_time: return "s";
  }
  return "";
}

}  // namespace

void print_direction(Axis a, const DirectionSpec& d, TextSink& out, const PrintOptions& o) {
  const bool polar = is_polar(a);
  out.put(axis_name(a, o));
  out.put(' ');
  switch (d.type) {
    case ControlType::velocity:
      out.put("velocity ");
      put_quantity(out, d.velocity, polar ? "rad/s" : "mm/s");
      if (d.adaptive) out.put(" adaptive");
      break;
    case ControlType::force:
      out.put("force ");
      put_quantity(out, d.force.setpoint, polar ? "Nmm" : "N");
      put_gain(out, d.force.gain);
      out.put(" compliance ");
      put_quantity(out, d.force.compliance, polar ? "rad/Nmm" : "mm/N");
      if (d.shared_vision) {
        out.put(" and ");
        put_vision(out, a, d.vision);
      }
      break;
    case ControlType::vision:
      put_vision(out, a, d.vision);
      break;
    case ControlType::tracking:
      out.put("track on ");
      out.put(to_string(d.tracking.source));
      put_gain(out, d.tracking.gain);
      if (d.tracking.source == TrackingSource::velocities) {
        out.put(" min speed ");
        put_quantity(out, d.tracking.min_speed, "mm/s");
      } else {
        out.put(" min force ");
        put_quantity(out, d.tracking.min_force, "N");
      }
      break;
  }
  if (d.feedforward) out.put(" with feedforward");
}

void print_comparison(const Comparison& c, TextSink& out, const PrintOptions& o) {
  put_subject(out, c, o);
  out.put(' ');
  out.put(to_string(c.op));
  out.put(' ');
  put_quantity(out, c.value, subject_unit(c));
}

void print_condition(const Condition& c, TextSink& out, const PrintOptions& o) {
  for (int i = 0; i < c.count; ++i) {
    if (i > 0) out.put(c.items[i].connective == Connective::or_ ? " or " : " and ");
    print_comparison(c.items[i], out, o);
  }
}

void print_subtask(const SubtaskSpec& s, TextSink& out, const PrintOptions& o, int level) {
  put_indent(out, o, level);
  out.put(s.kind == BlockKind::task ? "TASK " : "SUBTASK ");
  out.put(s.title.c_str());
  out.put(" {\n");
  put_indent(out, o, level + 1);
  out.put("task frame: ");
  out.put(to_string(s.relation));
  out.put('\n');
  if (!s.skill.empty()) {
    put_indent(out, o, level + 1);
    out.put("skill: ");
    out.put(s.skill.c_str());
    out.put('\n');
  }
  for (Axis a : kAllAxes) {
    put_indent(out, o, level + 1);
    print_direction(a, s.direction(a), out, o);
    out.put('\n');
  }
  if (!s.until.empty()) {
    put_indent(out, o, level + 1);
    out.put("until ");
    print_condition(s.until, out, o);
    out.put('\n');
  }
  if (!s.abort_if.empty()) {
    put_indent(out, o, level + 1);
    out.put("abort if ");
    print_condition(s.abort_if, out, o);
    out.put('\n');
  }
  if (s.timeout_s > 0.0) {
    put_indent(out, o, level + 1);
    out.put("timeout ");
    put_quantity(out, s.timeout_s, "s");
    out.put('\n');
  }
  put_indent(out, o, level);
  out.put("}\n");
}

void print_program(const Program& p, TextSink& out, const PrintOptions& o) {
  for (int t = 0; t < p.task_count; ++t) {
    const TaskBlock& b = p.tasks[t];
    if (t > 0) out.put('\n');
    if (!b.grouped) {
      if (b.count == 1 && b.first < p.subtask_count) print_subtask(p.subtasks[b.first], out, o, 0);
      continue;
    }
    out.put("TASK ");
    out.put(b.title.c_str());
    out.put(" {\n");
    for (int i = b.first; i < b.first + b.count && i < p.subtask_count; ++i) {
      if (i > b.first) out.put('\n');
      print_subtask(p.subtasks[i], out, o, 1);
    }
    out.put("}\n");
  }
}

}  // namespace visforce::tff
