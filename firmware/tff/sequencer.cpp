#include "tff/sequencer.hpp"

#include <cmath>

namespace visforce::tff {

const char* to_string(SequencerPhase p) {
  switch (p) {
    case SequencerPhase::idle: return "idle";
    case SequencerPhase::running: return "running";
    case SequencerPhase::finished: return "finished";
    case SequencerPhase::aborted: return "aborted";
    case SequencerPhase::timed_out: return "timed_out";
  }
  return "?";
}

const char* to_string(ClauseKind k) {
  switch (k) {
    case ClauseKind::none: return "none";
    case ClauseKind::until: return "until";
    case ClauseKind::abort: return "abort";
    case ClauseKind::timeout: return "timeout";
  }
  return "?";
}

bool evaluate(const Comparison& c, const TaskInputs& in, const ConditionContext& ctx) {
  double x = 0.0;
  switch (c.subject) {
    case Subject::force: x = in.W_tf[index(c.axis)]; break;
    case Subject::feature_distance:
    case Subject::feature_angle: {
      const FeatureInput& f = in.feature[index(c.axis)];
      if (!f.valid || f.age_us > ctx.max_feature_age_us || f.age_us < 0) return false;
      x = f.value;
      break;
    }
    case Subject::relative_distance: x = ctx.relative_distance_mm; break;
    case Subject::elapsed_time: x = ctx.elapsed_s; break;
  }
  if (!std::isfinite(x)) return false;
  switch (c.op) {
    case Comparator::greater: return x > c.value;
    case Comparator::less: return x < c.value;
    case Comparator::greater_equal: return x >= c.value;
    case Comparator::less_equal: return x <= c.value;
  }
  return false;
}

ConditionMatch evaluate(const Condition& c, const TaskInputs& in, const ConditionContext& ctx) {
  ConditionMatch m;
  int i = 0;
  while (i < c.count) {
    // One and-group: items[i] .. up to the next `or`.
    int j = i + 1;
    while (j < c.count && c.items[j].connective != Connective::or_) ++j;
    bool all = true;
    for (int k = i; k < j && all; ++k) all = evaluate(c.items[k], in, ctx);
    if (all) {
      m.matched = true;
      m.first = static_cast<std::uint8_t>(i);
      m.count = static_cast<std::uint8_t>(j - i);
      return m;
    }
    i = j;
  }
  return m;
}

ConditionContext Sequencer::context(const TaskInputs& in, TimeUs now) const {
  ConditionContext ctx;
  ctx.relative_distance_mm = in.path_length_mm - path_at_entry_mm_;
  ctx.elapsed_s = static_cast<double>(now - entered_at_) * 1e-6;
  ctx.max_feature_age_us = max_feature_age_us;
  return ctx;
}

void Sequencer::enter(std::uint8_t subtask, const TaskInputs& in, TimeUs now) {
  active_ = subtask;
  entered_at_ = now;
  path_at_entry_mm_ = std::isfinite(in.path_length_mm) ? in.path_length_mm : 0.0;
}

void Sequencer::start(const Program& p, const TaskInputs& in, TimeUs now) {
  last_fired_ = FiredCondition{};
  enter(0, in, now);
  phase_ = p.subtask_count > 0 ? SequencerPhase::running : SequencerPhase::finished;
}

SequencerStep Sequencer::step(const Program& p, const TaskInputs& in, TimeUs now) {
  SequencerStep r;
  r.active = active_;
  r.phase = phase_;
  if (phase_ != SequencerPhase::running || active_ >= p.subtask_count) {
    if (phase_ == SequencerPhase::running) phase_ = r.phase = SequencerPhase::finished;
    return r;
  }
  const SubtaskSpec& s = p.subtasks[active_];
  const ConditionContext ctx = context(in, now);

  FiredCondition fired;
  fired.subtask = active_;
  SequencerPhase next_phase = SequencerPhase::running;
  auto from_match = [&](const Condition& c, const ConditionMatch& m, ClauseKind kind) {
    fired.kind = kind;
    fired.first = m.first;
    fired.count = m.count;
    fired.pos = c.items[m.first].pos;
    fired.subject = c.items[m.first].subject;
    fired.axis = c.items[m.first].axis;
  };
  if (const ConditionMatch m = evaluate(s.abort_if, in, ctx); m.matched) {
    from_match(s.abort_if, m, ClauseKind::abort);
    next_phase = SequencerPhase::aborted;
  } else if (s.timeout_s > 0.0 && ctx.elapsed_s >= s.timeout_s) {
    fired.kind = ClauseKind::timeout;
    fired.pos = s.pos;
    next_phase = SequencerPhase::timed_out;
  } else if (const ConditionMatch u = evaluate(s.until, in, ctx); u.matched) {
    from_match(s.until, u, ClauseKind::until);
    next_phase = active_ + 1 < p.subtask_count ? SequencerPhase::running
                                               : SequencerPhase::finished;
  } else {
    return r;  // keep running the active subtask
  }

  r.transitioned = true;
  r.previous = active_;
  r.fired = fired;
  last_fired_ = fired;
  phase_ = next_phase;
  if (fired.kind == ClauseKind::until && next_phase == SequencerPhase::running) {
    enter(static_cast<std::uint8_t>(active_ + 1), in, now);
  }
  r.active = active_;
  r.phase = phase_;
  return r;
}

}  // namespace visforce::tff
