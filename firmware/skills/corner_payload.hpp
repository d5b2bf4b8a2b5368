#pragma once
// What the corner-aware contour skill's vision side hands to its control side in the
// VisionResult payload (partitions/skill_hooks.hpp): the latest corner event, counted, and the
// look-ahead. Host tools (the emulator's --frames log) decode it with this same definition.

#include <cstdint>

#include "path/speed_preview.hpp"

namespace visforce::skills {

struct CornerPayload {
  std::uint32_t corner_id = 0;  ///< increments per detected corner
  std::uint32_t refine_id = 0;  ///< increments per refinement
  double turn = 0.0;            ///< rad, + left (about abs z)
  double theta_before = 0.0;    ///< normal angle of the tool line before the corner (towards the free side)
  double vertex_x = 0.0, vertex_y = 0.0;  ///< the contour's vertex (mm, abs)
  double offset_x = 0.0, offset_y = 0.0;  ///< (7.4)'s offset corner (mm)
  double start_x = 0.0, start_y = 0.0;    ///< where the tool's corner manoeuvre starts (mm)
  bool look_ahead_edge = true;            ///< the top lines see an edge (§7.4)
  double kappa_ahead = 0.0;               ///< largest |κ| of the tool path between tool and camera (1/mm)
  bool feedforward = false;               ///< the tool is matched in the path log: (6.20) is available
  // The adaptive cruise speed's preview of the path ahead (path/speed_preview.hpp), when the
  // subtask's speed is `adaptive`: station i lies i·preview_station_mm ahead of the tool centre
  // at the exposure, (preview_x, preview_y).
  float preview_x = 0.0f, preview_y = 0.0f;  ///< mm, abs
  float preview_station_mm = 0.0f;
  float preview_r_AB_mm = 0.0f;    ///< the chord the end-effector turn was computed for
  std::uint8_t preview_kappa = 0;  ///< stations with κ
  std::uint8_t preview_turn = 0;   ///< stations with the end-effector turn φ'
  float kappa[path::kPreviewStations] = {};    ///< 1/mm
  float ee_turn[path::kPreviewStations] = {};  ///< rad/mm
};

}  // namespace visforce::skills
