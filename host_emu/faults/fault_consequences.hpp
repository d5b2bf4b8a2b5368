#pragma once
// What each fault kind may end in (docs/safety.md, "Fault campaign"): the named safe stops that
// are its documented consequence. A run with that fault either completes (rides through) or
// stops for one of these reasons; any other stop is a finding. The table is the campaign's
// oracle (runner/run_invariants.hpp), written from the single-fault tests (test/fault) and the
// trip order of the supervisor (docs/safety.md, "Trip reasons").

#include <string>
#include <vector>

namespace visforce::emu {

/// The stop reasons (safety::to_string(TripReason)) a fault of `kind` may cause; empty for an
/// unknown kind. `overload` is the stage-overload pseudo-kind.
const std::vector<std::string>& stop_reasons_for(const std::string& kind);

}  // namespace visforce::emu
