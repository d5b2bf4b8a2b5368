#pragma once
// The emulator's faults as data (docs/user-guide.md, "Faults"): the kinds, their parameters and
// time windows, one table that the `--fault` parser, the scenario loader ([faults]) and the
// documentation agree on.
//
//   --fault KIND[:ARGS][@FROM[-TO]]
//     ARGS   a bare number for the kind's main parameter, or name=value pairs separated by
//            commas (the first may be the bare number): can_drop:0.05, can_burst:frames=12,period_s=1
//     FROM, TO  simulated seconds; the fault is active for FROM <= t < TO (default: the whole run)
//
// A `--fault` becomes scenario overrides: `faults.KIND.<param>=v`, `faults.KIND.from_s`,
// `faults.KIND.to_s`, so `[faults.KIND]` in a scenario file and `--set faults.KIND.rate=0.1` are
// the same thing. One fault per kind. `overload:PARTITION.STAGE=US[,...]` is the exception: it
// becomes the firmware timing keys `timing.inject.PARTITION.STAGE_us`, `timing.inject.from_s`,
// `timing.inject.to_s` (the stage monitors' execution-time injection).

#include <cstdint>
#include <limits>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace visforce::emu {

/// A malformed fault: the message names the kind, parameter and problem.
class FaultError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct FaultParamInfo {
  const char* name;
  double default_value;
  double min, max;
  const char* help;
};

struct FaultKindInfo {
  const char* kind;
  const char* where;       ///< where the emulator injects it
  const char* summary;     ///< what it does
  std::vector<FaultParamInfo> params;  ///< the first is the main parameter (a bare number)
};

/// Every fault kind the emulator knows, in documentation order.
const std::vector<FaultKindInfo>& fault_kinds();
const FaultKindInfo* find_fault_kind(const std::string& kind);

inline constexpr double kFaultForever = std::numeric_limits<double>::infinity();

/// One fault of a run: its kind, every parameter (defaults filled in) and its window.
struct FaultSpec {
  std::string kind;
  std::map<std::string, double> params;
  double from_s = 0.0;
  double to_s = kFaultForever;  ///< exclusive; infinity: to the end of the run
  double param(const std::string& name) const;
  bool windowed() const { return from_s > 0.0 || to_s < kFaultForever; }
};

/// The faults of a run (the scenario's [faults] section after overrides).
struct FaultsSpec {
  std::vector<FaultSpec> faults;
  const FaultSpec* find(const std::string& kind) const;
  bool empty() const { return faults.empty(); }
};

/// Checks a fault's kind, parameter names and ranges and its window; fills in the defaults.
/// Throws FaultError.
FaultSpec make_fault(const std::string& kind, const std::map<std::string, double>& params, double from_s, double to_s);

/// One `--fault` argument as scenario overrides ("key=value"). Throws FaultError.
std::vector<std::string> fault_overrides(const std::string& arg);

/// The fault kinds as a Markdown table (docs/user-guide.md is checked against it).
std::string fault_kinds_markdown();

}  // namespace visforce::emu
