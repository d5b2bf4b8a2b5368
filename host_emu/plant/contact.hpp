#pragma once
// Contact of the compliant, rotationally symmetric tool with the workpieces (docs/emulator.md,
// "Contact"). Quasi-static: the tool is massless at the scale of the 1 kHz integrator, so each
// step maps the NOMINAL tool pose (where forward kinematics puts the undeflected tool) to the
// ACTUAL (deflected) tool pose and the contact wrench.
//
// Sign conventions (the firmware's camera-setup and tool corrections, eq. 6.14 and 6.16 of the
// book, must undo exactly these):
//   * Forces and moments are those the workpiece exerts ON THE ROBOT (on the tool). A lateral
//     contact force points away from the object (along the contour's outward normal, plus the
//     friction part along the tangent).
//   * The tool deflects in the direction of that force: p_actual = p_nominal + k_inv·F
//     (lateral, isotropic compliance k_inv = 1/k in mm/N). The tool keeps its orientation.
//   * The camera mounting deflects the same way with its own stiffness:
//     p_cam_actual = p_cam_fk + F / k_cam (camera_pose_under_load()).
//   * The wrench is expressed on abs axes; its moment is about the ACTUAL tool centre.

#include "core/frames.hpp"
#include "plant/workpieces.hpp"

namespace visforce::emu {

/// The tool: a cylinder of radius r_t whose axis is the tool frame's z axis; its end face lies
/// in the tool frame's xy plane, at the tool centre (the task frame origin), and the tool
/// extends along +z_tool (towards the robot).
struct ToolParams {
  double radius = 12.5;        ///< r_t (mm): Appendix E.1
  double compliance = 0.09;    ///< lateral k_inv (mm/N): §6.5.1 (§7.4: 1/13.2)
  double friction = 0.3;       ///< Coulomb μ (steel probe on PVC / painted wood; not given)
  double axial_stiffness = 20.0;  ///< N/mm, against the table or the top face (not given)
  double face_radius = 15.0;   ///< r_f (mm) of the flat end face pressed on the door (not given)
};

/// Result of one planar (lateral) contact step, in the workpiece plane.
struct LateralContactResult {
  bool in_contact = false;
  bool sliding = false;
  Vec2 centre_actual = Vec2::Zero();  ///< deflected tool centre (mm)
  Vec2 force = Vec2::Zero();          ///< on the robot (N)
  double normal_force = 0.0;          ///< force along the contact normal (N, >= 0)
  double tangential_force = 0.0;      ///< along the contour tangent (N; friction)
  ContourPoint contact;               ///< contact point on the contour, normal at it
  /// In an inside corner the disc touches two walls: `contact` is the first, second_contact
  /// the other; force and normal_force are then the resultant of both (frictionless: the
  /// wedge holds the disc).
  bool two_walls = false;
  Vec2 second_contact = Vec2::Zero();
};

/// Disc of radius r_t on a lateral spring (compliance k_inv) against a contour, with Coulomb
/// friction. The probe's own lateral spring is the stick spring: while the disc sticks, its
/// actual centre stays where it was and the tangential spring force grows; when it would exceed
/// μ·F_n the disc slides, keeping |F_t| = μ·F_n against the motion. No contact when the
/// nominal disc does not reach the contour (signed distance of the nominal centre >= r_t).
/// At an inside (concave) corner the disc pushed out of one wall can still overlap the other:
/// it then rests where it touches both (the walls offset by r_t meet), and the force is the
/// resultant of the two walls.
class LateralContact {
 public:
  LateralContact(const Contour& contour, double radius, double compliance, double friction);
  /// One step from the nominal tool centre (wp plane). Allocation-free.
  LateralContactResult step(const Vec2& centre_nominal);
  /// Forgets the stick state (the next contact starts without tangential preload).
  void reset();

 private:
  /// With the disc at `c` touching `first`: if it still overlaps another wall, moves c to
  /// where it touches both and returns true (second_point: the foot on the other wall).
  bool wedge(const ContourPoint& first, Vec2& c, Vec2& second_point);

  const Contour* contour_;
  double r_, kinv_, mu_;
  bool was_in_contact_ = false;
  Vec2 prev_actual_ = Vec2::Zero();
  ContourPoint prev_contact_{};   // the contact point of the previous step
  bool prev_on_normal_ = false;   // prev_actual_ lies on its normal at distance r: its foot
  bool prev_slid_ = false;        // the previous step slid, with
  double prev_target_ = 0.0;      //   this friction ratio (±μ)
  double prev_gain_ = 0.0;        //   and tangential shift e / compression,
  double prev_gain2_ = 0.0;       //   that of the step before,
  int slide_run_ = 0;             //   and the number of such steps in a row
  ClosestHint hint_;
  ClosestHint wedge_hint_;
};

/// In-plane Coulomb friction with the probe's lateral spring as the stick spring, for the face
/// contacts (table, top face, door): tracks the tangential deflection e (actual − nominal).
class StickSlip {
 public:
  /// compliance: the lateral k_inv (mm/N); friction: μ.
  StickSlip(double compliance, double friction) : kinv_(compliance), mu_(friction) {}
  /// Advances with the nominal contact point moved by `displacement` (any vector; its part
  /// along `normal` is ignored) under normal force fn (N). Returns the friction force on the
  /// robot (N), tangent to the surface; deflection() is the tangential deflection (mm).
  Vec3 step(const Vec3& displacement, const Vec3& normal, double fn);
  void reset() { e_.setZero(); sliding_ = false; }
  const Vec3& deflection() const { return e_; }
  bool sliding() const { return sliding_; }

 private:
  double kinv_, mu_;
  Vec3 e_ = Vec3::Zero();
  bool sliding_ = false;
};

/// Output of a 3D contact step.
struct ContactOutput {
  Pose T_abs_tool_actual = Pose::Identity();  ///< nominal pose shifted by the deflection
  Wrench W_abs = Wrench::Zero();  ///< on the robot, abs axes, moment about the actual tool centre
  Vec3 deflection_abs = Vec3::Zero();  ///< actual − nominal tool centre (mm)
  bool lateral = false;   ///< touching a side wall (the contour)
  bool vertical = false;  ///< pressing on the table, the top face or the door
  double normal_force = 0.0;   ///< lateral contact: force along the contour normal (N)
  double penetration = 0.0;    ///< vertical/face contact: spring compression (mm)
  LateralContactResult planar;  ///< the lateral step, in the workpiece plane
};

/// A prism workpiece standing on a table (§4.5.1, §6, §7): lateral contact with the side wall
/// (the contour) where the tool's height range overlaps the prism, vertical contact with the
/// top face or the table (axial spring of stiffness ToolParams::axial_stiffness at the tool
/// centre, no moment). The tool axis is taken as the workpiece z axis (the book's planar tasks
/// keep it vertical); which horizontal surface supports the tool follows the motion: once the
/// tool is above the top face over the outline it stays on the top face until it leaves it.
class PrismContact {
 public:
  PrismContact(const Workpiece& workpiece, const Pose& T_abs_wp, const ToolParams& tool,
               bool table = true);
  ContactOutput step(const Pose& T_abs_tool_nominal);
  void reset();
  const Pose& T_abs_wp() const { return T_abs_wp_; }

 private:
  const Workpiece* wp_;
  Pose T_abs_wp_, T_wp_abs_;
  ToolParams tool_;
  bool table_;
  LateralContact lateral_;
  StickSlip vertical_friction_;
  bool on_top_ = false;
  bool have_prev_ = false;
  Vec3 prev_nominal_wp_ = Vec3::Zero();
};

/// The car door of §8.4: the tool's flat end face (radius r_f, normal −z_tool) pressed on the
/// cylindrical surface. The contact is a Winkler bed (pressure proportional to the local
/// penetration) whose total stiffness for a flat, aligned face is `normal_stiffness`; a tilted
/// face carries the load off-centre, which gives moments about the tool x and y axes that vanish
/// when the face is aligned with the surface (which is what "zero torque about tx and ty"
/// controls). Friction: StickSlip in the tangent plane. The face is integrated on a polar grid.
class DoorContact {
 public:
  /// normal_stiffness: N/mm for full face contact (the book saw the force oscillate on the
  /// very stiff door; default 150 N/mm, ten times the probe's lateral stiffness).
  DoorContact(const DoorSurface& door, const Pose& T_abs_door, const ToolParams& tool,
              double normal_stiffness = 150.0);
  ContactOutput step(const Pose& T_abs_tool_nominal);
  void reset();

  static constexpr int kRings = 8;
  static constexpr int kSpokes = 24;

 private:
  const DoorSurface* door_;
  Pose T_abs_door_, T_door_abs_;
  ToolParams tool_;
  double k_area_;  // N/mm per mm² (Winkler modulus)
  StickSlip friction_;
  bool have_prev_ = false;
  Vec3 prev_nominal_ = Vec3::Zero();
};

/// Pose of the camera under a contact force: the camera mounting (and the wrist behind it)
/// deflects by F / k_cam along the force on the robot, orientation unchanged (§6.4.3, the
/// deformation that eq. 6.14 corrects). F_abs: the contact force on the robot (N, abs axes).
Pose camera_pose_under_load(const Pose& T_abs_cam_fk, const Vec3& F_abs, double k_cam);

/// Camera-setup stiffness of §7.4 (N/mm), also the default for §6 (same robot and wrist).
inline constexpr double kCameraSetupStiffness = 21.2;
/// Tool stiffness of §7.4 (N/mm) and compliance of §6.5.1 (mm/N).
inline constexpr double kToolStiffnessCorner = 13.2;
inline constexpr double kToolComplianceContour = 0.09;

}  // namespace visforce::emu
