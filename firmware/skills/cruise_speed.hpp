#pragma once
// Adaptive cruise speed along a contour (beyond the book, which slows down only at corners, §7):
// the task's velocity set-point (`x: velocity V adaptive`) is a cruise speed, lowered ahead of
// what the robot cannot follow at it and raised again, planned from the path preview
// (path/speed_preview.hpp) so that no joint has to be scaled by the joint solve.
//
// At a station i, d_i ahead of the tool, whose end-effector turn is φ'_i (rad/mm) and whose
// tool-path curvature is κ_i, the speed v may be at most
//   joint speed:  v·|r_j + φ'_i·w_j| <= s_v·q̇max_j                        for every joint j
//   joint accel.: v²·|dφ'/ds|_i·|w_j| <= (1 − s_a)·q̈max_j                  (the turn building up)
//   force:        v²·|κ_i| <= c_f                                          (the feedforward's residual)
// where r (rad/s per mm/s) and w (rad/s per rad/s) are the joint rates of a unit tool speed along
// the task x axis and of a unit end-effector turn about the task z axis, from the Jacobian
// (feed_joint_rates). s_v keeps a share of every joint's speed for the corrections (force,
// tracking, visual servoing). The force bound: a task frame lagging the path by e turns the
// tool into the contour at v·e, which the force loop absorbs with ΔF = v·e/(K^f·k_inv); the
// tracking loop (6.7) leaves e = δω/K^tr of a feedforward error δω = ρ·v·κ, so
//   ΔF = ρ·v²·κ/(K^tr·K^f·k_inv)  ⇒  c_f = ΔF_max·K^tr·K^f·k_inv/ρ
// with ρ the feedforward's relative residual (docs/skills.md measures it).
// The planned speed is the largest that can still be brought down to every station's cap at the
// tangential acceleration a the joints allow (s_a of q̈max along the path):
//   v_target = min(V, min_i √(cap_i² + 2·a·d_i)),
// and beyond the last station with a known turn the turn is taken as the largest a smooth
// contour can ask for (CruiseConfig::unseen_turn), so a short preview slows the cruise down.

#include "core/frames.hpp"
#include "core/types.hpp"
#include "path/speed_preview.hpp"

namespace visforce::skills {

/// Joint rates of the feed: per mm/s of tool speed along the task x axis (the end effector
/// translating with it), and per rad/s of end-effector turn about the task z axis (through the
/// tool centre). From J_ee = ∂[v_ee; ω]/∂q and the task/end-effector relation.
struct FeedJointRates {
  bool ok = false;
  JointVec per_speed = JointVec::Zero();  ///< rad/s per mm/s
  JointVec per_turn = JointVec::Zero();   ///< rad/s per rad/s
};
FeedJointRates feed_joint_rates(const Mat6& J_ee, const Pose& T_ee_tf);

struct CruiseConfig {
  JointVec qdot_max = JointVec::Constant(1.0);  ///< rad/s (robot limits)
  JointVec qddot_max = JointVec::Constant(3.0); ///< rad/s² (robot limits)
  double speed_share = 0.85;  ///< s_v: share of each joint's speed the feed may use
  double accel_share = 0.5;   ///< s_a: share of each joint's acceleration for the tangential one
  double force_coeff = 0.0;   ///< c_f (mm²/s² per 1/mm of curvature); 0: no force cap
  double max_accel = 2000.0;  ///< mm/s²: the tangential acceleration never exceeds this
  /// |φ'| assumed just beyond the stations with a known turn (rad/mm): what the preview cannot
  /// see yet must still be stoppable for. With B's contour within 60° of the chord (sharper is a
  /// corner, §7), |φ'| = |sin(α_B − α_A)|/(r_AB·cos α_B) <= 2/r_AB. 0: none.
  double unseen_turn = 0.0;
};

/// What limits the speed at the binding station.
enum class CruiseLimit : std::uint8_t { setpoint, joint_speed, joint_accel, curve_force, unseen };
const char* to_string(CruiseLimit l);

struct CruisePlan {
  double target = 0.0;  ///< mm/s: the speed to command now
  double accel = 0.0;   ///< mm/s²: the tangential acceleration the joints allow now
  CruiseLimit limit = CruiseLimit::setpoint;
  int station = -1;     ///< the binding station (-1: the set-point)
};

/// The speed cap of station i of the preview (mm/s; +inf without a limit) and what sets it.
double station_cap(const path::SpeedPreview& p, int i, const FeedJointRates& r, const CruiseConfig& c,
                   CruiseLimit* limit = nullptr);

/// The plan for a preview whose station 0 the tool has passed by `travelled_mm`, for the
/// cruise speed `v_set`. No allocation.
CruisePlan plan_cruise(const path::SpeedPreview& p, double travelled_mm, double v_set, const FeedJointRates& r,
                       const CruiseConfig& c);

}  // namespace visforce::skills
