#pragma once
// What the path ahead asks of the robot, per mm of tool travel (beyond the book; the planner
// that turns it into a speed is skills/cruise_speed.hpp, docs/skills.md "Adaptive cruise
// speed"). From the path log (6.14), the tool path between the tool and the camera, plus the
// contour the image's look-ahead lines see beyond the camera, at stations Δs apart from the tool
// centre A on:
//
//  * κ_i: the tool path's curvature over an arc-length window, the turn of the logged (unwrapped)
//    θ across it divided by its length (a fixed length, unlike a fixed number of entries, which
//    stretches with the speed);
//  * φ'_i: how much the end effector turns per mm of tool travel under the camera-centring law
//    (6.3)-(6.6): it keeps the point B on the contour at r_AB from A, so its heading is that of
//    the chord A→B, |AB| = r_AB, A on the tool path and B on the contour (the log's points moved
//    back by r_t along their normal). On a circle of tool-path radius R the chord turns with the
//    radius: φ' = 1/R.
//
// κ reaches as far as the log (the camera, r_AB ahead); φ' only as far as the chord's far end
// can be placed: the log plus the look-ahead point, about the look-ahead distance beyond the tool.

#include <cstdint>

#include "core/types.hpp"
#include "path/path_log.hpp"

namespace visforce::path {

inline constexpr int kPreviewStations = 16;

struct SpeedPreviewConfig {
  double station_mm = 4.0;        ///< Δs between stations
  double kappa_window_mm = 10.0;  ///< arc length each κ_i is taken over (centred on the station)
  double r_AB_mm = 55.0;          ///< tool centre to the camera's contour point B (6.3)
  double r_t = 12.5;              ///< tool radius (mm): the contour lies r_t behind the log's points
  /// +1: the log's points lie on the +normal side of the contour (ContourVisionConfig::offset_sign).
  double offset_sign = 1.0;
};

struct SpeedPreview {
  int n_kappa = 0;  ///< stations with κ (station i at i·station_mm ahead of the tool)
  int n_turn = 0;   ///< stations (a prefix) with φ'
  double station_mm = 4.0;
  float kappa[kPreviewStations] = {};    ///< 1/mm, + a left turn
  float ee_turn[kPreviewStations] = {};  ///< φ' (rad/mm), + counter-clockwise about abs z
};

/// The tool path at arc length s of the log (linear between entries, clamped at the ends).
Vec3 log_point_at(const PathLog& log, double s);

/// The preview from the tool at log arc length `s_tool`; `ahead` (may be null) is a contour
/// point (not offset) beyond the newest entry, e.g. from the image's look-ahead lines. No allocation.
SpeedPreview speed_preview(const PathLog& log, double s_tool, const SpeedPreviewConfig& cfg, const Vec2* ahead);

}  // namespace visforce::path
