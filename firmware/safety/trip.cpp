#include "safety/trip.hpp"

namespace visforce::safety {

const char* to_string(TripReason r) {
  switch (r) {
    case TripReason::none: return "none";
    case TripReason::watchdog: return "watchdog";
    case TripReason::drive_stop: return "drive_stop";
    case TripReason::timing_overrun: return "timing_overrun";
    case TripReason::can_bus_off: return "can_bus_off";
    case TripReason::encoder_fault: return "encoder_fault";
    case TripReason::analog_fault: return "analog_fault";
    case TripReason::non_finite: return "non_finite";
    case TripReason::ft_sensor_fault: return "ft_sensor_fault";
    case TripReason::ft_sample_stale: return "ft_sample_stale";
    case TripReason::sensor_overload: return "sensor_overload";
    case TripReason::contact_force: return "contact_force";
    case TripReason::contact_torque: return "contact_torque";
    case TripReason::joint_position: return "joint_position";
    case TripReason::joint_velocity: return "joint_velocity";
    case TripReason::task_speed_linear: return "task_speed_linear";
    case TripReason::task_speed_angular: return "task_speed_angular";
    case TripReason::vision_stale: return "vision_stale";
    case TripReason::contact_lost: return "contact_lost";
  }
  return "unknown_trip_reason";
}

void describe(const TripRecord& r, tff::TextSink& out) {
  out.put(to_string(r.reason));
  out.put(" at cycle ");
  out.put_int(static_cast<std::int64_t>(r.cycle));
  out.put(" (t = ");
  out.put_number(static_cast<double>(r.time_us) * 1e-6);
  out.put(" s)");
  if (r.reason == TripReason::none) return;
  out.put(": ");
  out.put(r.what);
  if (r.axis >= 0) {
    out.put('[');
    out.put_int(r.axis);
    out.put(']');
  }
  out.put(" = ");
  out.put_number(r.value);
  out.put(", limit ");
  out.put_number(r.limit);
}

}  // namespace visforce::safety
