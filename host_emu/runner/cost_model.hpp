#pragma once
// The execution times the lockstep scheduler charges to the partitions, stage by stage
// (docs/emulator.md, "Execution-time model"; docs/timing.md). Lockstep runs as fast as the host
// allows, so the host's own step times mean nothing for the firmware's timing; instead the
// emulator's StageClock (emu_hal.hpp) answers every stage end a partition reports with the
// simulated time the stage costs here, plus any time the scenario injects into it
// (`timing.inject.<partition>.<stage>_us`). The partitions' stage monitors (firmware/rt/
// stage_monitor.hpp) measure those times like real ones: overruns, degradation and the
// timing_overrun stop all run on them, deterministically. The host's measured step times go to
// host_timing.json.
//
// The figures are nominal times for the production board, above the estimates of
// docs/timing.md (Cortex-M7 instruction counts × 1.5 cycles per instruction at 400 MHz) and
// below the stage budgets of rt::kControlBudget / rt::kVisionBudget, as a board within its
// budgets would be. They are a model, not a measurement of a board.

#include <cstdint>
#include <limits>

#include "core/types.hpp"
#include "rt/stage_monitor.hpp"

namespace visforce::emu {

/// Control stages (work as the control partition reports it: 0 = nothing done). The totals
/// are those of the emulator's earlier whole-step model (170 µs per cycle before the program
/// runs, 320 µs running a generic subtask, 380 µs with a skill), so that the drive references
/// reach the servos at the same simulated times as before; every stage stays within its
/// budget (rt::kControlBudget).
struct ControlCostTable {
  std::uint32_t kinematics_us = 55;          ///< encoders, FK and Jacobians
  std::uint32_t force_acquisition_us = 45;   ///< SCHUNK driver cycle and force pipeline
  std::uint32_t program_us = 10;             ///< mailbox, sequencer, hybrid controller (work 1)
  std::uint32_t skill_us = 30;               ///< a skill's control hooks besides (work 2)
  std::uint32_t safety_us = 15;              ///< SafetySupervisor::check
  std::uint32_t joint_solve_us = 125;        ///< outputs, work bit 0: relation, (A.9), DLS solve
  std::uint32_t drives_us = 50;              ///< outputs, work bit 1: drive step, DAC frames
  std::uint32_t skill_outputs_us = 30;       ///< outputs, work bit 2: a skill's relation and end-effector turn
  std::uint32_t logging_us = 20;             ///< pose sample, telemetry record, status
};

/// Vision stages.
struct VisionCostTable {
  std::uint32_t grab_us = 150;            ///< frame hand-over and pose at exposure (work 1; 30 µs idle)
  std::uint32_t idle_us = 30;             ///< grab without a frame to process (work 0)
  std::uint32_t per_scan_line_us = 40;    ///< isef_scan: ISEF over one line and its edge search (work = lines)
  std::uint32_t per_kilopixel_us = 60;    ///< relative_area: per 1000 pixels (work = pixels)
  std::uint32_t fits_us = 15;             ///< TLS tangent, corner check
  std::uint32_t geometry_us = 20;         ///< contour geometry and path log append (work 2)
  std::uint32_t matching_us = 40;         ///< nearest logged entry
  std::uint32_t feedforward_us = 10;      ///< curvature and feedforward
  std::uint32_t logging_us = 20;          ///< publish and log record
};

inline std::uint32_t control_stage_cost_us(const ControlCostTable& t, rt::ControlStage s, std::uint32_t work) {
  if (work == 0) return 0;
  switch (s) {
    case rt::ControlStage::kinematics: return t.kinematics_us;
    case rt::ControlStage::force_acquisition: return t.force_acquisition_us;
    case rt::ControlStage::hybrid_controller: return t.program_us + (work >= 2 ? t.skill_us : 0u);
    case rt::ControlStage::safety: return t.safety_us;
    case rt::ControlStage::outputs:
      return ((work & 1u) ? t.joint_solve_us : 0u) + ((work & 2u) ? t.drives_us : 0u) +
             ((work & 4u) ? t.skill_outputs_us : 0u);
    case rt::ControlStage::logging: return t.logging_us;
    case rt::ControlStage::count: break;
  }
  return 0;
}

inline std::uint32_t vision_stage_cost_us(const VisionCostTable& t, rt::VisionStage s, std::uint32_t work) {
  switch (s) {
    case rt::VisionStage::grab: return work == 0 ? t.idle_us : t.grab_us;
    case rt::VisionStage::isef_scan: return t.per_scan_line_us * work;
    case rt::VisionStage::relative_area:
      return static_cast<std::uint32_t>((static_cast<std::uint64_t>(t.per_kilopixel_us) * work) / 1000u);
    case rt::VisionStage::fits: return work ? t.fits_us : 0u;
    case rt::VisionStage::geometry: return work ? t.geometry_us : 0u;
    case rt::VisionStage::matching: return work ? t.matching_us : 0u;
    case rt::VisionStage::feedforward: return work ? t.feedforward_us : 0u;
    case rt::VisionStage::logging: return work ? t.logging_us : 0u;
    case rt::VisionStage::count: break;
  }
  return 0;
}

/// Extra execution time per stage (scenario keys `timing.inject.control.<stage>_us`,
/// `timing.inject.vision.<stage>_us`, the window `timing.inject.from_s` / `to_s`): charged
/// once per cycle, at the stage's first stamp, to cycles that start inside [from, to).
struct TimingInjection {
  std::uint32_t control_us[rt::kControlBudget.kStages] = {};
  std::uint32_t vision_us[rt::kVisionBudget.kStages] = {};
  TimeUs from_us = 0;
  TimeUs to_us = std::numeric_limits<TimeUs>::max();

  bool any() const {
    for (std::uint32_t v : control_us) {
      if (v != 0) return true;
    }
    for (std::uint32_t v : vision_us) {
      if (v != 0) return true;
    }
    return false;
  }
  bool active(TimeUs cycle_start_us) const { return cycle_start_us >= from_us && cycle_start_us < to_us; }
};

}  // namespace visforce::emu
