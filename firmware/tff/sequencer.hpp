#pragma once
// Until-conditions and the subtask sequencer (traded control, §4.5.1).
//
// A condition is a list of comparisons joined by `and` and `or`, `and` binding tighter: it is
// true when any of its and-groups has all comparisons true. A comparison on a vision feature
// that is invalid or stale is false.
//
// Each control cycle: step the sequencer first, then run the controller on the subtask it
// reports active. Per step, in this order: the abort clause (the program stops, aborted), the
// timeout (stops, timed_out), the until clause (next subtask, or finished after the last).
// At most one transition per step, so every subtask runs for at least one cycle.

#include <cstdint>

#include "core/types.hpp"
#include "tff/hybrid_controller.hpp"
#include "tff/task_spec.hpp"

namespace visforce::tff {

/// What a condition sees besides the TaskInputs: the subtask-relative quantities.
struct ConditionContext {
  double relative_distance_mm = 0.0;  ///< path length since the subtask started
  double elapsed_s = 0.0;             ///< time since the subtask started
  TimeUs max_feature_age_us = ControllerSettings{}.max_feature_age_us;
};

/// The and-group of a condition that is satisfied.
struct ConditionMatch {
  bool matched = false;
  std::uint8_t first = 0;  ///< index of its first comparison
  std::uint8_t count = 0;  ///< number of comparisons in the group
};

bool evaluate(const Comparison& c, const TaskInputs& in, const ConditionContext& ctx);
ConditionMatch evaluate(const Condition& c, const TaskInputs& in, const ConditionContext& ctx);

enum class SequencerPhase : std::uint8_t {
  idle,       ///< not started
  running,
  finished,   ///< the last subtask's until-condition fired
  aborted,    ///< an abort clause fired
  timed_out,  ///< a subtask ran longer than its timeout
};
const char* to_string(SequencerPhase p);

enum class ClauseKind : std::uint8_t { none, until, abort, timeout };
const char* to_string(ClauseKind k);

/// Which condition ended a subtask: clause kind, and for until/abort the satisfied group,
/// with the source position and subject of its first comparison.
struct FiredCondition {
  ClauseKind kind = ClauseKind::none;
  std::uint8_t subtask = 0;
  std::uint8_t first = 0;  ///< first comparison of the satisfied and-group
  std::uint8_t count = 0;  ///< comparisons in that group (0 for a timeout)
  SourcePos pos;           ///< of the first comparison (timeout: of the subtask header)
  Subject subject = Subject::elapsed_time;
  Axis axis = Axis::x;
};

struct SequencerStep {
  SequencerPhase phase = SequencerPhase::idle;
  std::uint8_t active = 0;     ///< subtask to control this cycle (the last one when stopped)
  bool transitioned = false;   ///< this step ended a subtask
  std::uint8_t previous = 0;   ///< the subtask that ended (when transitioned)
  FiredCondition fired;        ///< why (when transitioned)
};

class Sequencer {
 public:
  /// Starts subtask 0 at `now`. An empty program is finished at once.
  void start(const Program& p, const TaskInputs& in, TimeUs now);
  /// One control cycle (see file comment). No allocation.
  SequencerStep step(const Program& p, const TaskInputs& in, TimeUs now);

  SequencerPhase phase() const { return phase_; }
  std::uint8_t active() const { return active_; }
  TimeUs entered_at() const { return entered_at_; }
  const FiredCondition& last_fired() const { return last_fired_; }
  ConditionContext context(const TaskInputs& in, TimeUs now) const;

  TimeUs max_feature_age_us = ControllerSettings{}.max_feature_age_us;

 private:
  void enter(std::uint8_t subtask, const TaskInputs& in, TimeUs now);

  SequencerPhase phase_ = SequencerPhase::idle;
  std::uint8_t active_ = 0;
  TimeUs entered_at_ = 0;
  double path_at_entry_mm_ = 0.0;
  FiredCondition last_fired_;
};

}  // namespace visforce::tff
