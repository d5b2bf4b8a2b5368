#pragma once
// The response to a trip, for the control partition to carry out in the same cycle:
//   1. zero twist: the commanded task-frame twist and joint velocities are replaced by zero
//      before the outputs stage, so this cycle's references are 0 V;
//   2. drives tripped: hal::kuka361::Kuka361Drives::trip(reason, now) writes 0 V on every
//      reference, disables the drives and applies the brakes in one call, latching the reason.
// Both are requested on every cycle while the trip is latched (trip() keeps the first reason),
// so that nothing can move the robot until the supervisor and the drives have been reset.

#include "kuka361/drives.hpp"
#include "safety/supervisor.hpp"

namespace visforce::safety {

struct StopCommand {
  bool zero_twist = false;   ///< command V_tf = 0 and q̇ = 0 this cycle
  bool trip_drives = false;  ///< call Kuka361Drives::trip(drive_reason, now) this cycle
  hal::kuka361::StopReason drive_reason = hal::kuka361::StopReason::none;
};

/// The drive layer's reason for a supervisor trip. The drive layer has no reason of its own for
/// limits it does not know about (forces, speeds, sensor ages, vision, contact, timing); those
/// are reported to it as emergency_stop, the software equivalent of the stop button. The
/// supervisor's TripRecord keeps the real reason.
hal::kuka361::StopReason drive_stop_reason(TripReason r);

/// What to do this cycle for the verdict (nothing unless tripped).
StopCommand stop_command(const SafetyVerdict& v);

}  // namespace visforce::safety
