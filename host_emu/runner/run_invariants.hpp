#pragma once
// The invariants a run with injected faults must keep (docs/safety.md, "Fault campaign"),
// checked on its outputs (summary.json, control.csv, world.csv, vision.csv, can.log), not only
// on its outcome:
//   - it exited normally and wrote its summary; no NaN or Inf in any log;
//   - it completed, or stopped safely for a named reason that is a documented consequence of
//     one of its faults (faults/fault_consequences.hpp);
//   - from the cycle of the trip on, the commanded twist is zero and the drives are at 0 V with
//     the power off (tripped or disabled), and stay so;
//   - the true contact force never exceeds the hard ceiling, and stays above the task's force
//     limit for no longer than the reaction time;
//   - no log record was dropped, and the logs hold as many records as the summary counts.

#include <string>
#include <vector>

namespace visforce::emu {

struct InvariantLimits {
  double force_ceiling_n = 400.0;  ///< safety::kForceCeiling: never, whatever the task
  double force_limit_n = 200.0;    ///< the task's limit (firmware.force_limit_n)
  double reaction_s = 0.1;         ///< longest stretch of true force above the task limit
};

struct RunVerdict {
  std::string outcome;      ///< summary outcome, or "crash" / "hang"
  std::string stop_reason;  ///< safety.reason of a safe stop ("" if none)
  bool crashed = false;     ///< abnormal exit, no summary, or killed by the time limit
  bool unnamed_stop = false;
  std::vector<std::string> violations;  ///< one line each; empty when every invariant holds
};

/// `exit_status` as from run_processes (kTimedOut for a hang); `fault_kinds` of the faults the
/// run had (for the stop-reason oracle).
RunVerdict check_run_invariants(const std::string& dir, int exit_status, const std::vector<std::string>& fault_kinds,
                                const InvariantLimits& limits);

}  // namespace visforce::emu
