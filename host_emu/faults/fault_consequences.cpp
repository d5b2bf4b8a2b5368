#include "faults/fault_consequences.hpp"

#include <map>

namespace visforce::emu {

const std::vector<std::string>& stop_reasons_for(const std::string& kind) {
  // A lost, late, garbled or misaddressed F/T reply only ages the sample (ft_sample_stale);
  // corrupted frames also raise the error counters up to bus-off. Before the program runs (the
  // sensor's start-up and the taring) the partition stops on its own: force_sensor_failed.
  // A bad gauge is seen by the driver (ft_sensor_fault) or, while it is not yet seen (a stuck
  // gauge takes 20 replies), its wrong wrench acts on the force loop: the force and contact
  // checks. Vision faults stop on vision_stale after the hold, or a programmed subtask timeout
  // runs out while the task holds; while frames still come, but rarely, the contour is followed
  // on older measurements and the tool may leave it (contact_lost), or meet an inside corner
  // that vision has not yet seen and push into its second wall until the force limit stops it
  // (contact_force): the controller does not yet slow down with the vision rate. An occluding object is an exposed image with a wrong scene
  // in it: what vision measures in it can command any motion, and the supervisor's motion and
  // force limits are what stop it. A glitching encoder is a measured joint speed or position
  // out of range, or the drive layer's own check (drives_tripped, before the program runs). An
  // overloaded stage is timing_overrun, or the sample, watchdog or vision result it starves
  // (rare vision results, as rare frames, may also lose the contour).
  static const std::vector<std::string> vision = {"vision_stale", "subtask_timeout"};
  // The force loop follows an undetectable drift: the robot moves until a force or motion
  // limit stops it.
  static const std::vector<std::string> drift = {"contact_lost", "contact_force", "contact_torque", "sensor_overload",
                                                 "joint_position", "joint_velocity", "task_speed_linear"};
  static const std::map<std::string, std::vector<std::string>> table = {
      {"can_drop", {"ft_sample_stale", "force_sensor_failed"}},
      {"can_burst", {"ft_sample_stale", "force_sensor_failed"}},
      {"can_delay", {"ft_sample_stale", "force_sensor_failed"}},
      {"can_corrupt", {"ft_sample_stale", "can_bus_off", "force_sensor_failed"}},
      {"can_wrong_id", {"ft_sample_stale", "force_sensor_failed"}},
      {"can_busoff", {"can_bus_off", "ft_sample_stale", "force_sensor_failed"}},
      {"ft_saturate", {"ft_sensor_fault", "sensor_overload", "contact_force", "contact_torque", "force_sensor_failed"}},
      {"ft_stuck", {"ft_sensor_fault", "contact_lost", "contact_force", "contact_torque", "sensor_overload", "force_sensor_failed"}},
      {"ft_drift", drift},
      {"cam_drop", {"vision_stale", "subtask_timeout", "contact_lost", "contact_force"}},
      {"cam_black", vision},
      {"cam_saturated", vision},
      {"cam_occlude", {"vision_stale", "subtask_timeout", "contact_lost", "contact_force", "contact_torque", "sensor_overload",
                       "task_speed_linear", "task_speed_angular", "joint_velocity", "joint_position"}},
      {"enc_glitch", {"joint_velocity", "joint_position", "encoder_fault", "drives_tripped"}},
      {"overload", {"timing_overrun", "ft_sample_stale", "watchdog", "force_sensor_failed", "vision_stale", "subtask_timeout",
                    "contact_lost"}},
  };
  static const std::vector<std::string> none;
  const auto it = table.find(kind);
  return it == table.end() ? none : it->second;
}

}  // namespace visforce::emu
