#include "plant/contact.hpp"

#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

#include "core/units.hpp"

namespace visforce::emu {

// ---- LateralContact ------------------------------------------------------------------------

LateralContact::LateralContact(const Contour& contour, double radius, double compliance,
                               double friction)
    : contour_(&contour), r_(radius), kinv_(compliance), mu_(friction) {
  if (!(radius > 0.0) || !(compliance > 0.0) || friction < 0.0) {
    throw std::invalid_argument("LateralContact: need radius > 0, compliance > 0, friction >= 0");
  }
}

void LateralContact::reset() {
  was_in_contact_ = false;
  prev_on_normal_ = false;
  prev_slid_ = false;
  hint_ = ClosestHint{};
  wedge_hint_ = ClosestHint{};
}

LateralContactResult LateralContact::step(const Vec2& centre_nominal) {
  LateralContactResult res;
  // The queries below need the point, normal and distance only: s and theta are filled in
  // for the reported contact point alone (Contour::complete).
  const ContourPoint cp = contour_->closest_point(centre_nominal, &hint_);
  res.contact = cp;
  if (cp.distance >= r_) {  // the nominal disc does not reach the contour
    was_in_contact_ = false;
    res.centre_actual = centre_nominal;
    contour_->complete(res.contact);
    return res;
  }
  // Frictionless position: the disc pushed back along the distance gradient until it touches.
  const Vec2 n0 = cp.normal;
  const Vec2 t0(-n0.y(), n0.x());
  const Vec2 c0 = cp.point + r_ * n0;
  const double compression = r_ - cp.distance;  // mm, along n0
  // The disc on the tool-centre path shifted by e along the tangent at c0 (re-projected onto
  // the path), and the friction ratio F_t/F_n of the probe spring there.
  auto on_path = [&](double e, ContourPoint& at) {
    if (e == 0.0) {
      at = cp;
      return c0;
    }
    at = contour_->closest_point(c0 + e * t0, &hint_);
    return Vec2(at.point + r_ * at.normal);
  };
  auto ratio = [&](const Vec2& c, const ContourPoint& at, double& fn) {
    const Vec2 d = c - centre_nominal;
    fn = d.dot(at.normal);
    return d.dot(Vec2(-at.normal.y(), at.normal.x())) / fn;
  };
  Vec2 c_act = c0;
  ContourPoint ca = cp;
  res.sliding = mu_ == 0.0;
  bool slid = false;
  if (was_in_contact_ && mu_ > 0.0) {
    // Stuck: the disc stays where it was, as long as the spring force there lies in the cone.
    // The foot of the previous actual centre: the previous contact point itself when the disc
    // sat on its normal at distance r_t (one wall, and not beyond the centre of curvature of a
    // concave wall), else a query.
    ContourPoint at_prev = prev_on_normal_ ? prev_contact_ : contour_->closest_point(prev_actual_, &hint_);
    double fn_prev;
    const double rho_prev = ratio(prev_actual_, at_prev, fn_prev);
    if (fn_prev > 0.0 && std::abs(rho_prev) <= mu_) {
      c_act = prev_actual_;
      ca = at_prev;
    } else {
      // Sliding: the point of the path where |F_t| = μ·F_n, on the side the disc was stuck.
      const double sign = fn_prev > 0.0 ? std::copysign(1.0, rho_prev)
                                        : std::copysign(1.0, (prev_actual_ - c0).dot(t0));
      const double target = sign * mu_;
      // Start from e ∝ compression: the ratio e/compression extrapolated from the previous two
      // steps when they slid the same way (it changes smoothly from step to step), else the
      // flat-wall value μ.
      const bool same = prev_slid_ && prev_target_ == target;
      const double gain = !same ? target : (slide_run_ >= 2 ? 2.0 * prev_gain_ - prev_gain2_ : prev_gain_);
      double e = gain * compression;
      for (int it = 0; it < 8; ++it) {
        c_act = on_path(e, ca);
        double fn;
        const double rho = ratio(c_act, ca, fn);
        if (!(fn > 0.0) || rho == 0.0) break;
        const double e_next = e * target / rho;  // ρ(e) is nearly proportional to e
        const bool done = std::abs(e_next - e) < 1e-9;
        e = e_next;
        if (done) break;
      }
      c_act = on_path(e, ca);
      res.sliding = true;
      slid = true;
      slide_run_ = same ? slide_run_ + 1 : 1;
      prev_target_ = target;
      prev_gain2_ = prev_gain_;
      prev_gain_ = e / compression;
    }
  }
  res.in_contact = true;
  // Inside (concave) corners: pushed out of one wall, the disc may still overlap the other.
  Vec2 second_point;
  if (wedge(ca, c_act, second_point)) {
    res.two_walls = true;
    res.sliding = false;  // held by both walls
    res.second_contact = second_point;
  }
  res.centre_actual = c_act;
  res.force = (c_act - centre_nominal) / kinv_;  // the probe spring, on the robot
  res.contact = ca;
  res.contact.distance = 0.0;
  contour_->complete(res.contact);
  if (res.two_walls) {
    // The resultant of both walls; its tangential part (along the first wall) is what the
    // second wall pushes back, not friction.
    res.normal_force = res.force.norm();
    res.tangential_force = 0.0;
  } else {
    res.normal_force = res.force.dot(ca.normal);
    res.tangential_force = res.force.dot(Vec2(-ca.normal.y(), ca.normal.x()));
  }
  was_in_contact_ = true;
  prev_actual_ = c_act;
  prev_contact_ = ca;
  prev_slid_ = slid;
  prev_on_normal_ = !res.two_walls && r_ * ca.curvature > -0.5;
  return res;
}

bool LateralContact::wedge(const ContourPoint& first, Vec2& c, Vec2& second_point) {
  constexpr double kTol = 1e-9;
  // Another wall can only overlap the disc where a segment other than the first comes within
  // r_t of its centre: without one the query below would find nothing (the same answer).
  if (!contour_->other_segment_within(c, first.segment, r_ - 1e-7)) return false;
  const ContourPoint q = contour_->closest_point(c, &wedge_hint_);
  if (!(q.distance < r_ - 1e-7) || q.segment == first.segment) return false;
  // Two walls, each a half-plane at its foot: the centre where the disc touches both is the
  // intersection of the walls offset by r_t. Curved walls: re-linearise at the new feet.
  const Segment& s1 = contour_->segment(first.segment);
  const Segment& s2 = contour_->segment(q.segment);
  Vec2 p1 = first.point, n1 = first.normal, p2 = q.point, n2 = q.normal;
  for (int it = 0; it < 6; ++it) {
    const double det = n1.x() * n2.y() - n1.y() * n2.x();
    if (std::abs(det) < 1e-9) break;  // parallel walls: a channel the disc cannot enter
    const double b1 = n1.dot(p1) + r_, b2 = n2.dot(p2) + r_;
    const Vec2 next((b1 * n2.y() - b2 * n1.y()) / det, (n1.x() * b2 - n2.x() * b1) / det);
    const bool done = (next - c).squaredNorm() < kTol * kTol;
    c = next;
    if (done) break;
    const Segment::Foot f1 = s1.foot(c, std::numeric_limits<double>::quiet_NaN());
    const Segment::Foot f2 = s2.foot(c, std::numeric_limits<double>::quiet_NaN());
    p1 = f1.p;
    n1 = Vec2(f1.t.y(), -f1.t.x());
    p2 = f2.p;
    n2 = Vec2(f2.t.y(), -f2.t.x());
  }
  second_point = p2;
  return true;
}

// ---- StickSlip -----------------------------------------------------------------------------

Vec3 StickSlip::step(const Vec3& displacement, const Vec3& normal, double fn) {
  if (!(fn > 0.0)) {
    reset();
    return Vec3::Zero();
  }
  const Vec3 n = normal.normalized();
  Vec3 e = e_ - (displacement - n * n.dot(displacement));
  e -= n * n.dot(e);
  const double limit = mu_ * fn * kinv_;
  const double len = e.norm();
  sliding_ = len > limit;
  if (sliding_) e *= limit / len;
  e_ = e;
  return e / kinv_;
}

// ---- PrismContact --------------------------------------------------------------------------

PrismContact::PrismContact(const Workpiece& workpiece, const Pose& T_abs_wp,
                           const ToolParams& tool, bool table)
    : wp_(&workpiece),
      T_abs_wp_(T_abs_wp),
      T_wp_abs_(T_abs_wp.inverse()),
      tool_(tool),
      table_(table),
      lateral_(workpiece.outline, tool.radius, tool.compliance, tool.friction),
      vertical_friction_(tool.compliance, tool.friction) {}

void PrismContact::reset() {
  lateral_.reset();
  vertical_friction_.reset();
  on_top_ = false;
  have_prev_ = false;
}

ContactOutput PrismContact::step(const Pose& T_abs_tool_nominal) {
  ContactOutput out;
  const Vec3 c = T_wp_abs_ * T_abs_tool_nominal.translation();
  const double zb = c.z();
  const double h = wp_->height;
  Vec3 F = Vec3::Zero(), M = Vec3::Zero(), defl = Vec3::Zero();

  if (zb >= h) on_top_ = true;
  double support = -std::numeric_limits<double>::infinity();  // z of the supporting surface
  if (zb < h && on_top_) {
    // Still over the top face? (any part of the disc over the outline)
    if (wp_->outline.signed_distance(c.head<2>()) < tool_.radius) {
      support = h;
    } else {
      on_top_ = false;
    }
  }
  if (!on_top_) {
    if (h > 0.0 && zb < h) {
      const LateralContactResult lat = lateral_.step(c.head<2>());
      out.planar = lat;
      if (lat.in_contact) {
        out.lateral = true;
        out.normal_force = lat.normal_force;
        defl.head<2>() = lat.centre_actual - c.head<2>();
        const Vec3 f(lat.force.x(), lat.force.y(), 0.0);
        // The wall touches the tool along its height overlap; the resultant acts at mid-height.
        const double z_mid = 0.5 * (std::max(zb, 0.0) + h);
        // Two walls (inside corner): the resultant acts through the disc's centre line, as
        // each frictionless wall force does.
        const Vec2 at = lat.two_walls ? Vec2(lat.centre_actual - tool_.radius * lat.force.normalized())
                                      : lat.contact.point;
        const Vec3 p(at.x(), at.y(), z_mid);
        F += f;
        M += (p - (c + defl)).cross(f);
      }
    } else {
      lateral_.reset();
    }
    if (table_) support = 0.0;
  } else {
    lateral_.reset();
  }

  const double pen = support - zb;
  if (pen > 0.0) {
    const double fz = tool_.axial_stiffness * pen;
    const Vec3 disp = have_prev_ ? Vec3(c - prev_nominal_wp_) : Vec3::Zero();
    const Vec3 ft = vertical_friction_.step(disp, Vec3::UnitZ(), fz);
    F += Vec3(0.0, 0.0, fz) + ft;
    defl.z() += pen;  // the axial spring: the face rests on the surface
    defl += vertical_friction_.deflection();
    out.vertical = true;
    out.penetration = pen;
  } else {
    vertical_friction_.reset();
  }
  prev_nominal_wp_ = c;
  have_prev_ = true;

  const Mat3 R = T_abs_wp_.linear();
  out.W_abs.head<3>() = R * F;
  out.W_abs.tail<3>() = R * M;
  out.deflection_abs = R * defl;
  out.T_abs_tool_actual = T_abs_tool_nominal;
  out.T_abs_tool_actual.translation() += out.deflection_abs;
  return out;
}

// ---- DoorContact ---------------------------------------------------------------------------

DoorContact::DoorContact(const DoorSurface& door, const Pose& T_abs_door, const ToolParams& tool,
                         double normal_stiffness)
    : door_(&door),
      T_abs_door_(T_abs_door),
      T_door_abs_(T_abs_door.inverse()),
      tool_(tool),
      k_area_(normal_stiffness / (std::numbers::pi * tool.face_radius * tool.face_radius)),
      friction_(tool.compliance, tool.friction) {
  if (!(tool.face_radius > 0.0) || !(normal_stiffness > 0.0)) {
    throw std::invalid_argument("DoorContact: need face_radius > 0 and normal_stiffness > 0");
  }
}

void DoorContact::reset() {
  friction_.reset();
  have_prev_ = false;
}

ContactOutput DoorContact::step(const Pose& T_abs_tool_nominal) {
  ContactOutput out;
  out.T_abs_tool_actual = T_abs_tool_nominal;
  const Pose T = T_door_abs_ * T_abs_tool_nominal;
  const Vec3 c = T.translation();
  const Vec3 ex = T.linear().col(0), ey = T.linear().col(1);
  const double rf = tool_.face_radius;
  Vec3 F = Vec3::Zero(), M = Vec3::Zero();
  double max_pen = 0.0;
  const double sd_centre = door_->outline().signed_distance(door_->unroll(c));
  const bool reachable = door_->depth(c) > -rf - 1.0 && sd_centre < rf + 1.0;
  const bool check_each = sd_centre > -rf - 1.0;
  if (reachable) {
    for (int i = 0; i < kRings; ++i) {
      const double r0 = rf * i / kRings, r1 = rf * (i + 1) / kRings;
      const double rho = 0.5 * (r0 + r1);
      const double area = std::numbers::pi * (r1 * r1 - r0 * r0) / kSpokes;
      for (int j = 0; j < kSpokes; ++j) {
        const double phi = kTwoPi * (j + 0.5) / kSpokes;
        const Vec3 p = c + rho * (std::cos(phi) * ex + std::sin(phi) * ey);
        const double d = door_->depth(p);
        if (d <= 0.0) continue;
        if (check_each && door_->outline().signed_distance(door_->unroll(p)) >= 0.0) continue;
        const Vec3 n = Vec3(0.0, p.y(), p.z() + door_->radius()).normalized();
        const Vec3 f = k_area_ * d * area * n;
        F += f;
        M += (p - c).cross(f);
        max_pen = std::max(max_pen, d);
      }
    }
  }
  const double fn = F.norm();
  const Vec3 n_c = fn > 0.0 ? Vec3(F / fn) : Vec3::UnitZ();
  const Vec3 disp = have_prev_ ? Vec3(c - prev_nominal_) : Vec3::Zero();
  const Vec3 ft = friction_.step(disp, n_c, fn);
  const Vec3 e = friction_.deflection();
  // Moment about the actual (deflected) tool centre c + e; friction acts in the face plane.
  M -= e.cross(F);
  F += ft;
  prev_nominal_ = c;
  have_prev_ = true;
  out.vertical = fn > 0.0;
  out.penetration = max_pen;
  const Mat3 R = T_abs_door_.linear();
  out.W_abs.head<3>() = R * F;
  out.W_abs.tail<3>() = R * M;
  out.deflection_abs = R * e;
  out.T_abs_tool_actual.translation() += out.deflection_abs;
  return out;
}

Pose camera_pose_under_load(const Pose& T_abs_cam_fk, const Vec3& F_abs, double k_cam) {
  Pose T = T_abs_cam_fk;
  T.translation() += F_abs / k_cam;
  return T;
}

}  // namespace visforce::emu
