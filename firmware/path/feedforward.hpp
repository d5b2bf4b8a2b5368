#pragma once
// Curvature feedforward for planar contour following (§6.4.6) and for the arc round a corner
// (§7.3), with the tool-compliance correction (6.21).
//
// Sign convention (defined once here, used by every skill; docs/skills.md):
//  * κ is the signed curvature of the path in the direction of travel measured in the contour
//    plane about abs z (up): κ > 0 for a left (counter-clockwise seen from above) turn. It is
//    what the path log's dθ/ds gives (path_log.hpp).
//  * The task frame's y axis points away from the object, so the normal force ^t F_y is
//    positive in contact and F_y^d = +30 N as in the program of §6.3. The task frame's z axis is
//    then x × y; `task_z_up` = ẑ_t · ẑ_abs is +1 or −1. The book's setup has ẑ_t down
//    (task_z_up = −1, the object on the left of the direction of travel): that is why (6.18)
//    carries a minus sign against (3.8) — the rotation about a downward z of a left turn is
//    negative.
//  * The end-effector path lies on the object's side of the actual tool path by F_y/^t k
//    (the tool bends away from the object). With the object on the left (task_z_up = −1) a left
//    turn's centre is on the object's side and the end effector turns on the smaller radius,
//    which is (6.21) as printed; with the object on the right the correction changes sign.

namespace visforce::path {

/// Which side of the direction of travel the object lies on, for ŷ_t pointing away from it:
/// +1 left (task z down, the book's setup), −1 right (task z up).
inline double object_side(double task_z_up) { return task_z_up < 0.0 ? 1.0 : -1.0; }

/// κ^ee = κ / (1 − σ·κ·F_y/^t k), σ = object_side(task_z_up); the book's (6.21) is σ = +1.
/// Returns κ unchanged when the denominator would be ≤ 0.1 (a curve the end effector cannot
/// turn inside the tool's bend). (6.21)
double kappa_end_effector(double kappa, double F_y, double k_tool, double task_z_up);

/// ^t ω_z^ff about the task frame's z axis for a path of curvature κ (about abs z) travelled at
/// v_x: task_z_up · κ · v_x; the book's (6.18)/(6.20) with task_z_up = −1. (6.18), (6.20)
double rotation_feedforward(double kappa, double v_x, double task_z_up);

/// The corner arc of (7.5): the tool centre rounds a convex corner on an arc of radius r_t,
/// the end effector on r_t − F_y/^t k; returns the rate about the task z axis for a corner
/// turning by `turn_sign` (+1 left, −1 right): task_z_up · turn_sign · v / (r_t − F_y/^t k).
/// With the book's setup (left turn, task z down) this is the printed −v/(r_t − F_y/k). (7.5)
double corner_arc_feedforward(double v_x, double r_t, double F_y, double k_tool, double turn_sign,
                              double task_z_up);

}  // namespace visforce::path
