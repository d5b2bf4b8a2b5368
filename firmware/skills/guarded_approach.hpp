#pragma once
// Guarded approach with shared force + vision control on one axial direction (§8.3, type a1 of
// Fig. 4.3): v = v^f + v^vs with v^f = K^f·k_inv·(F^m − F^d) (Table 3.1) and v^vs = K^vs·d^m,
// d^m the probe-to-object distance the camera sees along the approach direction. While the
// camera sees no object beyond the probe, the vision part is held at its cap (about 60 mm/s
// in §8.3); it never exceeds the cap and stops (0) once the camera sees zero distance,
// leaving the force part to build the contact up to F^d. Without a usable view (stale vision,
// or an unexposed image: a blinded or covered camera, vision/exposure_check.hpp) the vision
// part is 0 and the force part alone approaches, at the force-only approach's 9 mm/s: a camera
// that cannot see must not read as "the object is far". Once the force shows contact (at
// least half of F^d, same sign) the vision part is 0 too, whatever the camera says: a view
// that reads "clear" or "still far" against a measured contact is wrong (an occluder, a
// calibration error), and the force part alone holds F^d.
//
// Sign: the direction's positive axis points towards the object, so the contact force on the
// robot is negative along it and F^d < 0 (−30 N): with F^m = 0, v^f = K·k_inv·30 = 9 mm/s.

namespace visforce::skills {

struct GuardedApproachConfig {
  double K_f = 4.0;        ///< 1/s (§8.3)
  double k_inv = 0.075;    ///< mm/N (§8.3)
  double F_d = -30.0;      ///< N (§8.3)
  double K_vs = 3.0;       ///< 1/s, §3.3: 2..5/s
  double v_vs_max = 60.0;  ///< mm/s, the cap (§8.3)
  /// Contact is F^m/F^d at or above this: half the set-point is far above the filtered force
  /// noise (the book's 3.5 N peak to peak before the 2.5 Hz filter, < 1 N after it) and is
  /// reached before F^d, so vision gives way as soon as the probe pushes.
  double contact_fraction = 0.5;
};

struct GuardedApproachOutput {
  double v_force = 0.0;   ///< mm/s
  double v_vision = 0.0;  ///< mm/s
  double v = 0.0;         ///< the sum (mm/s)
  bool capped = false;    ///< the vision part is at its cap (not visible, or far)
  bool in_contact = false;  ///< the force shows contact: the vision part is 0
};

/// What the camera tells the approach.
enum class ApproachView {
  no_measurement,  ///< no usable vision result: vision contributes nothing
  clear,           ///< no object beyond the probe in view: the vision part at its cap
  object,          ///< the object seen at `distance_mm` beyond the probe
};

/// One cycle of the shared law. (4.1)
GuardedApproachOutput guarded_approach(const GuardedApproachConfig& cfg, double F_m, ApproachView view, double distance_mm);

}  // namespace visforce::skills
