#pragma once
// The execution times the lockstep scheduler charges to the partitions (docs/emulator.md,
// "Execution-time model"). Lockstep runs as fast as the host allows, so the host's own step
// times mean nothing for the firmware's timing; instead each step is charged a simulated time
// from this table, which is deterministic and is what summary.json reports as
// timing.{control,vision}.{max_us,mean_us}. The host's measured step times go to
// host_timing.json. `extra_us` lets a test inject execution time into a stage.
//
// The figures are nominal budgets for the production board (Cortex-M7 at 400 MHz with the
// double-precision FPU), from the instruction counts of the host build under callgrind rounded
// up generously; the vision side is scaled so that the contour-following step lands in the
// 10-15 ms the book's C40 needed (Appendix D). They are a model, not a measurement of a board.

#include <cstdint>

#include "partitions/messages.hpp"

namespace visforce::emu {

struct ControlCostTable {
  std::uint32_t encoders_us = 15;
  std::uint32_t force_sensor_us = 40;     ///< SCHUNK driver cycle (CAN frames in and out)
  std::uint32_t force_processing_us = 30; ///< bias, gravity, Butterworth, (A.15)
  std::uint32_t kinematics_us = 45;       ///< FK and Jacobians
  std::uint32_t program_us = 60;          ///< mailbox, sequencer, hybrid controller
  std::uint32_t skill_us = 60;            ///< a skill's control hooks
  std::uint32_t joint_solve_us = 90;      ///< (A.9), DLS on the 6×6 Jacobian
  std::uint32_t drives_us = 15;           ///< drive sequencing and the DAC write
  std::uint32_t publish_us = 25;          ///< pose sample, telemetry, status
  std::uint32_t extra_us = 0;
};

struct VisionCostTable {
  std::uint32_t acquire_us = 100;       ///< frame hand-over, pose history, interpolation
  std::uint32_t per_scan_line_us = 900; ///< ISEF over one scan line and its edge search
  std::uint32_t per_pixel_ns = 60;      ///< plus the pixels the processing touched
  std::uint32_t geometry_us = 400;      ///< TLS fit, (6.10)-(6.14)
  std::uint32_t skill_us = 3000;        ///< a skill's own processing (matching, curvature, ...)
  std::uint32_t publish_us = 50;
  std::uint32_t extra_us = 0;
};

/// The charged time of one control step, from what its record says it did.
inline std::uint32_t control_cost_us(const ControlCostTable& t, const partitions::ControlRecord& r) {
  std::uint32_t us = t.encoders_us + t.force_sensor_us + t.force_processing_us + t.kinematics_us + t.drives_us +
                     t.publish_us + t.extra_us;
  if (r.phase == partitions::ControlPhase::running) {
    us += t.program_us + t.joint_solve_us;
    if (r.skill != partitions::SkillId::none) us += t.skill_us;
  }
  return us;
}

/// The charged time of one vision step that processed a frame.
inline std::uint32_t vision_cost_us(const VisionCostTable& t, const partitions::VisionResult& r) {
  std::uint32_t us = t.acquire_us + t.publish_us + t.extra_us;
  if (r.mode == partitions::VisionMode::none) return us;
  us += t.per_scan_line_us * r.scan_lines + static_cast<std::uint32_t>((static_cast<std::uint64_t>(t.per_pixel_ns) * r.pixels) / 1000u);
  us += t.geometry_us;
  if (r.mode == partitions::VisionMode::skill) us += t.skill_us;
  return us;
}

}  // namespace visforce::emu
