#pragma once
// Image-based 3D alignment of an eye-in-hand camera with a planar object (chapter 5). The task
// frame is the camera frame; every output is a camera twist [v; ω] on camera axes (x right of
// the image, y up, z into the camera; the object lies at z < 0).
//
// Rectangle (§5.1.3, Fig. 5.5), four steps; each step keeps the previous steps' control and
// starts when the previous steps' end conditions all hold:
//
//   1 centre ──(|e_x|,|e_y| < centre_px)──▶ 2 rotate z ──(|φ| < angle)──▶ 3 tilt x, y
//     ──(|Δα|,|Δβ| < tilt)──▶ 4 distance ──(|z^d − z^m| < depth_mm, all held
//     `hold_samples` images)──▶ done
//
//   1: v_x, v_y from XS_ra, YS_ra (A.29)/(A.30), turned into the centre offset in pixels
//      (e_x = XS_ra/N·w_p/2, e_y = YS_ra/N·h_p/2) and into mm at the depth (5.4).
//   2: ω_z from XYS_ra (A.31): φ = 2·XYS_ra/(w_p² − h_p²) for a w_p × h_p rectangle.
//   The orientation measurements (φ, Δα, Δβ) and the sizes w_p, h_p (depth) are averaged over
//   `average_samples` images (§5.3.5); the centring features are not (they need no averaging,
//   XS/YS being sums over the whole object, and the loop would lose its margin).
//   3: ω_x = K_θx·Δα (5.1), ω_y = K_θy·Δβ (5.2), Δα and Δβ averaged over `average_samples`
//      images (10, §5.3.5). Under perspective a tilt τ about x turns the side edges by ±a·τ/|z|
//      (a the half width), so Δα ≈ τ·x_w/|z| and likewise Δβ ≈ τ_y·y_w/|z| (y_w = x_w·h_p/w_p):
//      the gains are set as K_θx = K_tilt·|z^m|/x_w and K_θy = K_tilt·|z^m|/y_w, which makes the
//      loop's rate K_tilt whatever the object's size and distance, and the end condition is on
//      the tilt so estimated (τ̂_x = Δα·|z^m|/x_w). With the orbit feedforward of Fig. 5.2 — the translation that keeps the
//      object's centre (at depth z^m on the optical axis) still: v^ff = −ω × (0, 0, z^m), i.e.
//      v_y^ff = ω_x·z^m, v_x^ff = −ω_y·z^m.
//   4: v_z = −K_z·(z^d − z^m) (5.3) with z^m = −x_w·f/(w_p·μ_p) (5.4); as in the experiment of
//      §5.3.5 the rotations can be switched off for this step (freeze_rotations_in_step4, off by default:
//      Fig. 5.5 keeps every earlier step active).
//
// Circle and ellipse (§5.1.1, §5.1.2): steps 1, 2 (ellipse only: a circle has no axis) and 4 as
// above with the extents of the object; step 3 has no signed feature and searches the maximum
// of the perceived height (x tilt) and width (y tilt, ellipse) by hill climbing: rotate at
// ±ω_search with the orbit feedforward and reverse when the size shrinks. The book found this
// ill-conditioned near the goal; the end condition is Δh_p = w_p − h_p ≤ delta_h_px (circle).
//
// Signs: `tilt_sign` relates (5.1)/(5.2) to the camera rotation. With the vision module's angle
// convention (α, β counter-clockwise in the image) the rotation that makes the opposite sides
// parallel is ω_x = −K·Δα, ω_y = +K·Δβ; the unit test closes the loop on rendered images and
// checks that the default signs converge.

#include <cstdint>

#include "core/types.hpp"
#include "vision/alignment_features.hpp"
#include "vision/camera_model.hpp"

namespace visforce::skills {

enum class AlignmentObject : std::uint8_t { rectangle, circle, ellipse };
enum class AlignmentStep : std::uint8_t { centre = 1, rotate = 2, tilt = 3, distance = 4, done = 5 };
const char* to_string(AlignmentStep s);

inline constexpr int kMaxAverageSamples = 32;

/// Mean of the last `window` (≤ kMaxAverageSamples) values pushed.
struct MovingAverage {
  double ring[kMaxAverageSamples] = {};
  int count = 0;
  int next = 0;
  void reset() { count = next = 0; }
  double push(double value, int window);
};

struct AlignmentConfig {
  AlignmentObject object = AlignmentObject::rectangle;
  vision::CameraIntrinsics camera{};
  double x_w = 80.0;         ///< real width of the object (mm): long side or diameter, (5.4)
  double z_d = -300.0;       ///< desired depth of the object plane in the camera (mm, < 0), (5.3)
  double K_xy = 2.0;         ///< 1/s, centring
  double K_rz = 1.0;         ///< 1/s, rotation about z
  double K_tilt = 1.0;       ///< 1/s on the estimated tilt, (5.1), (5.2) (see file comment)
  int edge_window = 48;      ///< window on each edge (pixels, even)
  /// Edge angles by ISEF lines instead of the book's relative area (vision::EdgeMethod): finer
  /// tilt resolution.
  bool isef_edges = false;
  double K_z = 1.0;          ///< 1/s, (5.3)
  double tilt_sign_x = 1.0;  ///< see file comment
  double tilt_sign_y = 1.0;
  double rz_sign = 1.0;
  int average_samples = 10;  ///< §5.3.5
  // end conditions
  double centre_px = 1.0;
  double angle_rad = 0.005;
  double tilt_rad = 0.003;    ///< on the estimated tilt τ̂ (about 0.17°)
  double depth_mm = 1.0;
  int hold_samples = 5;
  /// §5.3.5: for the final distance step all rotations are switched off (the orientation
  /// measurements are too noisy to keep servoing on once their end conditions are met).
  bool freeze_rotations_in_step4 = false;
  // circle / ellipse step 3
  double omega_search = 0.02;  ///< rad/s
  int delta_h_px = 1;
};

struct AlignmentMeasurement {
  bool valid = false;
  double e_x_px = 0.0, e_y_px = 0.0;  ///< centre offsets (pixels)
  double phi = 0.0;                   ///< rotation of the long axis in the image (rad)
  double delta_alpha = 0.0, delta_beta = 0.0;  ///< averaged (rad)
  double tilt_x = 0.0, tilt_y = 0.0;           ///< estimated tilts τ̂ (rad)
  double w_p = 0.0, h_p = 0.0;        ///< pixels
  double z_m = 0.0;                   ///< (5.4) (mm)
};

struct AlignmentOutput {
  AlignmentStep step = AlignmentStep::centre;
  Twist V_cam = Twist::Zero();
  Twist V_ff = Twist::Zero();  ///< the orbit feedforward part of V_cam (Fig. 5.2)
  AlignmentMeasurement m{};
  bool conditions[4] = {};     ///< end conditions of steps 1..4 this image
  bool done = false;
};

class Alignment {
 public:
  AlignmentConfig config{};

  void reset();
  /// One image. No allocation.
  AlignmentOutput step(const vision::ImageView& image);
  /// The control law on already extracted features (what step() calls after feature
  /// extraction). `tilt_valid`: Δα, Δβ were measured (the rectangle's edge windows fit).
  AlignmentOutput step(const vision::SignedAreas& areas, double w_p, double h_p, bool tilt_valid, double delta_alpha,
                       double delta_beta);
  AlignmentStep current() const { return step_; }

 private:
  AlignmentStep step_ = AlignmentStep::centre;
  int held_ = 0;
  MovingAverage avg_alpha_, avg_beta_, avg_w_, avg_h_, avg_phi_;
  // hill climbing (circle/ellipse)
  double dir_x_ = 1.0, dir_y_ = 1.0;
  double last_h_ = -1.0, last_w_ = -1.0;
};

}  // namespace visforce::skills
