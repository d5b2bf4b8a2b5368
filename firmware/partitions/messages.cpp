#include "partitions/messages.hpp"

#include "partitions/firmware_config.hpp"

namespace visforce::partitions {

const char* to_string(SkillId s) {
  switch (s) {
    case SkillId::none: return "none";
    case SkillId::contour_following: return "contour_following";
    case SkillId::corner_following: return "corner_following";
    case SkillId::alignment: return "alignment";
    case SkillId::guarded_approach: return "guarded_approach";
    case SkillId::edge_following: return "edge_following";
    case SkillId::camera_positioning: return "camera_positioning";
    case SkillId::unknown: return "unknown";
  }
  return "unknown";
}

const char* to_string(ControlPhase p) {
  switch (p) {
    case ControlPhase::starting: return "starting";
    case ControlPhase::taring: return "taring";
    case ControlPhase::running: return "running";
    case ControlPhase::finished: return "finished";
    case ControlPhase::stopped: return "stopped";
    case ControlPhase::error: return "error";
  }
  return "unknown_phase";
}

const char* to_string(StopReason r) {
  switch (r) {
    case StopReason::none: return "none";
    case StopReason::program_finished: return "program_finished";
    case StopReason::program_aborted: return "program_aborted";
    case StopReason::subtask_timeout: return "subtask_timeout";
    case StopReason::skill_missing: return "skill_missing";
    case StopReason::skill_unknown: return "skill_unknown";
    case StopReason::skill_failed: return "skill_failed";
    case StopReason::no_program: return "no_program";
    case StopReason::force_sensor_failed: return "force_sensor_failed";
    case StopReason::drives_tripped: return "drives_tripped";
    case StopReason::drives_not_enabled: return "drives_not_enabled";
    case StopReason::safety_trip: return "safety_trip";
  }
  return "unknown_stop_reason";
}

const char* to_string(EventKind k) {
  switch (k) {
    case EventKind::overrun: return "overrun";
    case EventKind::level_change: return "level_change";
    case EventKind::safety_trip: return "safety_trip";
    case EventKind::vision_stale: return "vision_stale";
    case EventKind::vision_fresh: return "vision_fresh";
    case EventKind::deadline_miss: return "deadline_miss";
  }
  return "unknown_event_kind";
}

int timing_events(std::uint8_t partition, TimeUs t_us, const rt::CycleReport& r, const rt::DegradationEvent& d,
                  rt::TimingJudge judge, std::uint32_t cycle_budget_us, std::uint32_t period_us,
                  std::uint32_t worst_stage_us, PartitionEvent (&out)[2]) {
  int n = 0;
  PartitionEvent base;
  base.t_us = t_us;
  base.partition = partition;
  base.cycle = r.cycle;
  base.level = d.level;
  base.consecutive = d.consecutive_overruns;
  if (r.late(judge)) {
    const bool deadline = judge == rt::TimingJudge::deadline;
    PartitionEvent& e = out[n++];
    e = base;
    e.kind = deadline ? EventKind::deadline_miss : EventKind::overrun;
    e.duration_us = deadline ? r.response_us : r.duration_us;
    e.budget_us = deadline ? period_us : cycle_budget_us;
    e.stage_overruns = r.stage_overruns;
    e.worst_stage = r.worst_stage;
    e.worst_stage_us = worst_stage_us;
  }
  if (d.changed) {
    PartitionEvent& e = out[n++];
    e = base;
    e.kind = EventKind::level_change;
    e.previous = d.previous;
  }
  return n;
}

const char* to_string(VisionMode m) {
  switch (m) {
    case VisionMode::none: return "none";
    case VisionMode::contour: return "contour";
    case VisionMode::skill: return "skill";
  }
  return "unknown_vision_mode";
}

const char* to_string(VisionStatus s) {
  switch (s) {
    case VisionStatus::ok: return "ok";
    case VisionStatus::no_pose: return "no_pose";
    case VisionStatus::scan_failed: return "scan_failed";
    case VisionStatus::bad_geometry: return "bad_geometry";
    case VisionStatus::skill_failed: return "skill_failed";
    case VisionStatus::idle: return "idle";
    case VisionStatus::unexposed: return "unexposed";
  }
  return "unknown_vision_status";
}

const char* to_string(TaskFrameOrigin o) {
  switch (o) {
    case TaskFrameOrigin::tool: return "tool";
    case TaskFrameOrigin::tool_down: return "tool_down";
    case TaskFrameOrigin::camera: return "camera";
  }
  return "unknown_origin";
}

const char* to_string(ObjectSide s) {
  switch (s) {
    case ObjectSide::left: return "left";
    case ObjectSide::right: return "right";
  }
  return "unknown_side";
}

}  // namespace visforce::partitions
