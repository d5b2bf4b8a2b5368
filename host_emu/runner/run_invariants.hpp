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
//     limit for no longer than the reaction time; where a gauge drifts (ft_drift), the limit
//     is judged on what the sensor could show: the true force may exceed it by the drift
//     accumulated so far, which no check on the robot can observe; and from the stop on, the
//     robot coasting to rest with its drives off may add InvariantLimits::stop_overshoot_fraction
//     of the limit (the brakes then hold what the stop left);
//   - no log record was dropped, and the logs hold as many records as the summary counts.

#include <string>
#include <vector>

namespace visforce::emu {

/// An injected gauge drift: the bias grows by n_per_s from from_s while t < to_s.
struct ForceDrift {
  double n_per_s = 0.0;
  double from_s = 0.0;
  double to_s = 0.0;
  double at(double t) const;  ///< |drift| at t (N)
};

struct InvariantLimits {
  double force_ceiling_n = 400.0;  ///< safety::kForceCeiling: never, whatever the task
  double force_limit_n = 200.0;    ///< the task's limit (firmware.force_limit_n)
  double reaction_s = 0.1;         ///< longest stretch of true force above the task limit
  /// After the trip the drives are off (the same cycle) and the robot coasts to rest: in
  /// contact that adds k·Δx, with Δx ≈ v·t_stop/2. At up to 50 mm/s with the emulated arm's
  /// 40 ms to rest and 10-20 N/mm of tool and surface stiffness, about 10-20 N: 10 % of the
  /// 200 N limit. More than that held after a stop means the approach to the limit was too fast.
  double stop_overshoot_fraction = 0.1;
  std::vector<ForceDrift> drifts;  ///< from the run's ft_drift faults (drifts_of)
};

/// The ft_drift faults among `--fault` arguments (throws FaultError on a malformed one).
std::vector<ForceDrift> drifts_of(const std::vector<std::string>& fault_args);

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
