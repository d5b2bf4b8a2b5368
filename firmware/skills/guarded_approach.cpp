#include "skills/guarded_approach.hpp"

namespace visforce::skills {

// (4.1)
GuardedApproachOutput guarded_approach(const GuardedApproachConfig& cfg, double F_m, ApproachView view, double distance_mm) {
  GuardedApproachOutput out;
  out.v_force = cfg.K_f * cfg.k_inv * (F_m - cfg.F_d);
  out.in_contact = cfg.F_d != 0.0 && F_m / cfg.F_d >= cfg.contact_fraction;
  if (out.in_contact || view == ApproachView::no_measurement) {
    // in contact, or nothing from vision: the force part alone
  } else if (view == ApproachView::clear) {
    out.v_vision = cfg.v_vs_max;
    out.capped = true;
  } else if (distance_mm > 0.0) {
    out.v_vision = cfg.K_vs * distance_mm;
    if (out.v_vision >= cfg.v_vs_max) {
      out.v_vision = cfg.v_vs_max;
      out.capped = true;
    }
  }
  out.v = out.v_force + out.v_vision;
  return out;
}

}  // namespace visforce::skills
