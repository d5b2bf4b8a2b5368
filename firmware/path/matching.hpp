#pragma once
// Position-based matching of §6.4.4-6.4.5 and the curvature at the match (6.19): the actual
// tool pose (6.16) is predicted one vision period ahead (6.17) and used as an interpolating
// pointer into the path log; the curvature is the least-squares slope of θ over s of m logged
// entries lying symmetrically around the match (3.21), so it carries no phase lag.
//
// Everything here is planar, in the contour plane with abs axes: a pose is (x, y, θ) with θ the
// angle of the frame's x axis counter-clockwise about abs z (core/frames planar_pose()).

#include <cstdint>

#include "core/frames.hpp"
#include "core/status.hpp"
#include "path/path_log.hpp"
#include "vision/curvature.hpp"

namespace visforce::path {

struct PlanarPose {
  double x = 0.0;
  double y = 0.0;
  double theta = 0.0;
};

/// x, y and the angle of the x axis in the abs xy plane of a 3-D pose.
PlanarPose planar_of(const Pose& T_abs_x);

/// (6.16) with the plant's contract written as a vector: the actual tool centre is the
/// measured one shifted along the contact force by k_inv·F (F from the object onto the tool,
/// components on abs axes). With the book's task frame (ŷ_t away from the object, F_y > 0 in
/// contact) this is the printed shift (sin θ, −cos θ)·F_y·k_inv. (6.16)
PlanarPose actual_tool_position(const PlanarPose& measured, double F_abs_x, double F_abs_y, double k_inv);

/// (6.17): the tool pose one vision period T^vs ahead, moved along its x axis (the tangent) by
/// v_x·T^vs.
PlanarPose predict_tool_pose(const PlanarPose& actual, double v_x, double T_vs_s);

struct PathMatch {
  double index = 0.0;   ///< fractional logical index into the log
  double s = 0.0;       ///< arc length at the match (mm)
  double x = 0.0;       ///< the matched point on the logged path (mm)
  double y = 0.0;
  double theta = 0.0;   ///< interpolated logged θ (rad)
  double lateral_mm = 0.0;  ///< signed distance of the query from the path, + to the left
  double ahead_mm = 0.0;    ///< logged path length beyond the match
};

/// Nearest logged entry to (x, y), refined by projecting onto its two neighbouring segments.
/// `not_ready` with fewer than two entries; `out_of_range` when the query projects beyond either
/// end of the log by more than `max_overshoot_mm` (no logged path there). (6.17)
Result<PathMatch> match_position(const PathLog& log, double x, double y, double max_overshoot_mm = 1.0);

struct CurvatureAtMatch {
  vision::CurvatureEstimate fit{};
  int first = 0;      ///< logical index of the first entry used
  int m = 0;
  int asymmetry = 0;  ///< entries the window was shifted from the symmetric one (log ends)
};

/// κ (1/mm, + for a left turn) by (3.21)/(6.19) over m entries centred on `match_index`; the
/// window is shifted (and `asymmetry` set) where the log does not reach far enough.
/// `not_ready` when the log has fewer than m entries or m < 3; `ill_conditioned` when the
/// fit fails.
Result<CurvatureAtMatch> curvature_at(const PathLog& log, double match_index, int m,
                                      const vision::CurvatureConfig& config = {});

}  // namespace visforce::path
