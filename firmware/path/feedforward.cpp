#include "path/feedforward.hpp"

namespace visforce::path {

// (6.21)
double kappa_end_effector(double kappa, double F_y, double k_tool, double task_z_up) {
  if (!(k_tool > 0.0)) return kappa;
  const double den = 1.0 - object_side(task_z_up) * kappa * F_y / k_tool;
  return den > 0.1 ? kappa / den : kappa;
}

// (6.18), (6.20)
double rotation_feedforward(double kappa, double v_x, double task_z_up) {
  return (task_z_up < 0.0 ? -1.0 : 1.0) * kappa * v_x;
}

// (7.5)
double corner_arc_feedforward(double v_x, double r_t, double F_y, double k_tool, double turn_sign,
                              double task_z_up) {
  const double bend = k_tool > 0.0 ? F_y / k_tool : 0.0;
  double r = r_t - bend;
  if (r < 0.1 * r_t) r = 0.1 * r_t;
  return (task_z_up < 0.0 ? -1.0 : 1.0) * (turn_sign < 0.0 ? -1.0 : 1.0) * v_x / r;
}

}  // namespace visforce::path
