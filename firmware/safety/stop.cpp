#include "safety/stop.hpp"

namespace visforce::safety {

hal::kuka361::StopReason drive_stop_reason(TripReason r) {
  using hal::kuka361::StopReason;
  switch (r) {
    case TripReason::none: return StopReason::none;
    case TripReason::watchdog: return StopReason::watchdog_expired;
    case TripReason::drive_stop: return StopReason::drive_fault;
    case TripReason::encoder_fault: return StopReason::encoder_error;
    case TripReason::analog_fault: return StopReason::output_error;
    case TripReason::non_finite: return StopReason::command_invalid;
    case TripReason::joint_position: return StopReason::joint_limit;
    default: return StopReason::emergency_stop;
  }
}

StopCommand stop_command(const SafetyVerdict& v) {
  StopCommand c;
  if (!v.tripped) return c;
  c.zero_twist = true;
  c.trip_drives = true;
  c.drive_reason = drive_stop_reason(v.trip.reason);
  return c;
}

}  // namespace visforce::safety
