#pragma once
// Why the safety supervisor stopped the robot, and the record it keeps of it.
//
// Every trip has a named reason and carries the value that caused it with the limit it broke,
// so that a log line says what happened without a debugger: "contact_force at cycle 1234
// (t = 12.34 s): |F_tf| N = 412, limit 150". docs/safety.md lists every reason with its threshold, the
// response and the tests.

#include <cstdint>

#include "core/types.hpp"
#include "tff/text.hpp"

namespace visforce::safety {

/// Trip reasons in the order the supervisor checks them (the first one found is reported).
enum class TripReason : std::uint8_t {
  none = 0,
  watchdog,            ///< the control watchdog expired
  drive_stop,          ///< the drive layer stopped on its own (emergency stop, drive fault, ...)
  timing_overrun,      ///< the degradation policy reached safe stop (consecutive overruns)
  can_bus_off,         ///< the F/T sensor's CAN bus is off
  encoder_fault,       ///< the encoders reported an error
  analog_fault,        ///< the drive reference outputs reported an error
  non_finite,          ///< NaN or Inf in an input or a command
  ft_sensor_fault,     ///< the F/T driver reports a sensor fault (saturation, error bits, stuck gauge, ...)
  ft_sample_stale,     ///< the newest F/T sample is older than its limit (or there is none)
  sensor_overload,     ///< a raw sensor-frame component beyond the hard ceiling below the sensor range
  contact_force,       ///< |F| of the contact wrench in tf over the task's limit
  contact_torque,      ///< |M| of the contact wrench in tf over the task's limit
  joint_position,      ///< a joint beyond its range (by the margin, or moving further out)
  joint_velocity,      ///< a measured or commanded joint velocity over its limit
  task_speed_linear,   ///< |v| of the commanded task-frame twist over the limit (mm/s)
  task_speed_angular,  ///< |ω| of the commanded task-frame twist over the limit (rad/s)
  vision_stale,        ///< the vision result is too old and the skill says stop
  contact_lost,        ///< no contact for longer than the skill allows
};

inline constexpr int kTripReasonCount = static_cast<int>(TripReason::contact_lost) + 1;

const char* to_string(TripReason r);

/// What was measured when the supervisor tripped.
struct TripRecord {
  TripReason reason = TripReason::none;
  const char* what = "";   ///< the quantity and its unit ("|F_tf| N", "q rad", a driver status, ...)
  std::int8_t axis = -1;   ///< component index (joint, wrench or twist component), -1 for none
  double value = 0.0;      ///< the offending value (unit of the quantity; NaN/Inf for non_finite)
  double limit = 0.0;      ///< the limit it broke
  std::uint64_t cycle = 0; ///< control cycle of the trip
  TimeUs time_us = 0;      ///< time of the trip
};

/// One readable line, e.g. "contact_force at cycle 12 (t = 0.12 s): |F_tf| N = 412, limit 150".
void describe(const TripRecord& r, tff::TextSink& out);

}  // namespace visforce::safety
