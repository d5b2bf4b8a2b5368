#include "faults/fault_consequences.hpp"

#include <map>

namespace visforce::emu {

const std::vector<std::string>& stop_reasons_for(const std::string& kind) {
  // A lost, late, garbled or misaddressed F/T reply only ages the sample (ft_sample_stale);
  // corrupted frames also raise the error counters up to bus-off. Before the program runs (the
  // sensor's start-up and the taring) the partition stops on its own: force_sensor_failed. A bad gauge is seen by the
  // driver (ft_sensor_fault) or, while it is not yet seen (a stuck gauge takes 20 replies), its
  // wrong wrench acts on the force loop: the force and contact checks. Vision faults stop on
  // vision_stale after the hold; while frames still come, but rarely, the contour is followed
  // on older measurements and the tool may leave it (contact_lost: the controller does not yet
  // slow down with the vision rate, docs/safety.md); a camera that sees a wrong contour (an
  // occluding object) may steer the task off the part before that. A glitching encoder is a measured joint speed (or
  // position) out of range. An overloaded stage is timing_overrun, or the sample or the
  // watchdog it starves.
  static const std::vector<std::string> force_loop = {"contact_lost", "contact_force", "contact_torque", "sensor_overload"};
  static const std::map<std::string, std::vector<std::string>> table = {
      {"can_drop", {"ft_sample_stale", "force_sensor_failed"}},
      {"can_burst", {"ft_sample_stale", "force_sensor_failed"}},
      {"can_delay", {"ft_sample_stale", "force_sensor_failed"}},
      {"can_corrupt", {"ft_sample_stale", "can_bus_off", "force_sensor_failed"}},
      {"can_wrong_id", {"ft_sample_stale", "force_sensor_failed"}},
      {"can_busoff", {"can_bus_off", "ft_sample_stale", "force_sensor_failed"}},
      {"ft_saturate", {"ft_sensor_fault", "sensor_overload", "contact_force", "contact_torque", "force_sensor_failed"}},
      {"ft_stuck", {"ft_sensor_fault", "contact_lost", "contact_force", "contact_torque", "sensor_overload", "force_sensor_failed"}},
      {"ft_drift", force_loop},
      {"cam_drop", {"vision_stale", "contact_lost"}},
      {"cam_black", {"vision_stale"}},
      {"cam_saturated", {"vision_stale"}},
      {"cam_occlude", {"vision_stale", "contact_lost", "contact_force", "task_speed_angular", "joint_velocity"}},
      {"enc_glitch", {"joint_velocity", "joint_position", "encoder_fault"}},
      {"overload", {"timing_overrun", "ft_sample_stale", "watchdog", "force_sensor_failed"}},
  };
  static const std::vector<std::string> none;
  const auto it = table.find(kind);
  return it == table.end() ? none : it->second;
}

}  // namespace visforce::emu
