#pragma once
// Planar workpiece contours of the emulator's world (docs/emulator.md, "Workpieces").
//
// A Contour is the closed outline of a planar object in the xy plane of its workpiece frame wp
// (z up), made of smooth segments (straight lines, circular arcs, the E.1 offset sine, an
// ellipse) joined end to end. Conventions, used by every query:
//
//   * The outline runs counter-clockwise around the object: the object (the dark side, seen
//     by the camera) lies to the LEFT of the direction of increasing arc length s.
//   * The outward normal n points away from the object, i.e. to the right of the tangent t:
//     n = (t_y, -t_x).
//   * The signed distance of a point is positive outside the object (the free side, where the
//     tool is) and negative inside it; it is exact (the Euclidean distance to the outline).
//   * Curvature is the signed curvature dθ/ds of the oriented outline: positive where the
//     object is convex (bulges towards the free side), negative where it is concave. At a
//     sharp corner (a vertex between two segments whose tangents differ) it is +∞ (convex
//     corner) or −∞ (concave corner).
//
// Host code: the contour is built once (it allocates then) and queried allocation-free.

#include <cmath>
#include <limits>
#include <memory>
#include <vector>

#include "core/types.hpp"

namespace visforce::emu {

/// A point on a contour and what the queries report there.
struct ContourPoint {
  Vec2 point = Vec2::Zero();    ///< the point on the outline (mm, wp frame)
  Vec2 tangent = Vec2::UnitX(); ///< unit tangent, direction of increasing s
  /// Unit outward normal. For closest(): the gradient of the signed distance at the query
  /// point, which equals the outward normal of a smooth point and, at a vertex, points from
  /// the vertex to the query point (away from the object).
  Vec2 normal = -Vec2::UnitY();
  double s = 0.0;          ///< arc length of the point (mm) from the contour's start
  double theta = 0.0;      ///< tangent angle atan2(t_y, t_x) (rad)
  double curvature = 0.0;  ///< signed curvature (1/mm), > 0 convex; ±∞ at a vertex
  double distance = 0.0;   ///< closest(): signed distance of the query point (mm), > 0 outside
  bool vertex = false;     ///< the point is a sharp corner of the outline
  int segment = 0;         ///< index of the segment that holds the point
  double param = 0.0;      ///< the segment's native parameter τ of the point
};

/// One smooth piece of an outline. It has its own native parameter τ in [τ_begin, τ_end] (the
/// local arc length for lines and arcs, x for the offset sine, the eccentric angle for the
/// ellipse) and a local arc length u in [0, length()].
class Segment {
 public:
  virtual ~Segment() = default;
  virtual double length() const = 0;
  virtual double param_begin() const = 0;
  virtual double param_end() const = 0;
  /// Point, unit tangent and signed curvature at parameter tau (clamped to the segment).
  virtual void eval(double tau, Vec2& p, Vec2& t, double& curvature) const = 0;
  /// Local arc length u of parameter tau, and its inverse.
  virtual double arc_of_param(double tau) const = 0;
  virtual double param_of_arc(double u) const = 0;
  /// The point of this segment closest to q (clamped to the ends): its parameter, squared
  /// distance, and the point, tangent and curvature there. `hint` is a previous answer for a
  /// nearby query (or NaN for none), which a numerical segment may use as a starting point; the
  /// answer never depends on it beyond rounding.
  struct Foot {
    double param = 0.0;
    double dist2 = 0.0;
    Vec2 p = Vec2::Zero(), t = Vec2::UnitX();
    double curvature = 0.0;
  };
  virtual Foot foot(const Vec2& q, double hint) const = 0;
  /// Axis-aligned bounding box of the segment.
  virtual void bounds(Vec2& lo, Vec2& hi) const = 0;

 protected:
  /// The Foot of q at parameter tau (within the segment).
  Foot foot_at_param(const Vec2& q, double tau) const {
    Foot f;
    f.param = tau;
    eval(tau, f.p, f.t, f.curvature);
    f.dist2 = (q - f.p).squaredNorm();
    return f;
  }
};

/// Reusable state for a run of nearby closest() queries (renderer rows, consecutive contact
/// steps): the segment and parameter of the previous answer.
struct ClosestHint {
  int segment = -1;
  double param = 0.0;
};

/// A closed outline made of segments joined end to end (counter-clockwise around the object).
/// Copies share the (immutable) segments.
class Contour {
 public:
  Contour() = default;
  /// Takes the segments in order; the end of each must meet the start of the next (and the last
  /// the first) within 1e-6 mm, else std::invalid_argument.
  explicit Contour(std::vector<std::unique_ptr<Segment>> segments);

  /// Closest point of the outline to q, with the signed distance of q. Allocation-free.
  ContourPoint closest(const Vec2& q, ClosestHint* hint = nullptr) const;
  /// closest() without the arc length s and the tangent angle theta (both NaN): for iterations
  /// that use only the point, normal, curvature and distance. complete() adds them later, so
  /// that closest_point() then complete() gives exactly what closest() gives.
  ContourPoint closest_point(const Vec2& q, ClosestHint* hint = nullptr) const;
  /// Fills in s and theta of a point from closest_point().
  void complete(ContourPoint& cp) const;
  /// Signed distance of q (mm): > 0 outside the object, < 0 inside; optionally its gradient
  /// (the `normal` of closest()). Cheaper than closest(): no arc length, no curvature.
  double signed_distance(const Vec2& q, ClosestHint* hint = nullptr,
                         Vec2* gradient = nullptr) const;
  /// True when q lies inside the object (the dark side).
  bool inside(const Vec2& q) const { return signed_distance(q) < 0.0; }
  /// The point of the outline at arc length s (taken modulo length()). At a vertex the values
  /// of the segment that starts there are reported. distance = 0.
  ContourPoint at_arc_length(double s) const;
  /// Total length of the outline (mm).
  double length() const { return total_length_; }
  /// Arc length at which segment i starts.
  double segment_start(int i) const { return starts_[static_cast<std::size_t>(i)]; }
  int segment_count() const { return static_cast<int>(segments_.size()); }
  const Segment& segment(int i) const { return *segments_[static_cast<std::size_t>(i)]; }
  /// Turning angle of the tangent at the start of segment i (rad, > 0 left turn = convex
  /// corner); 0 where the outline is smooth.
  double corner_turn(int i) const { return turns_[static_cast<std::size_t>(i)]; }
  /// The vertex at the start of segment i and its pseudo-normal, the sum of the two one-sided
  /// right normals (the sign of the distance near a sharp corner).
  void corner_vertex(int i, Vec2& point, Vec2& pseudo_normal) const;
  /// True when the bounding box of a segment other than `segment` lies closer than d to q
  /// (so that no other segment can hold a point closer than d when it returns false).
  bool other_segment_within(const Vec2& q, int segment, double d) const;
  /// Bounding box of the whole outline.
  Vec2 bounds_lo() const { return lo_; }
  Vec2 bounds_hi() const { return hi_; }

 private:
  struct Nearest {
    int segment;
    Segment::Foot foot;
  };
  Nearest nearest(const Vec2& q, ClosestHint* hint) const;
  // Signed distance and its gradient at q given the nearest foot.
  double sign_and_normal(const Vec2& q, const Nearest& f, Vec2& normal, bool& vertex,
                         int& vertex_segment) const;

  std::vector<std::shared_ptr<const Segment>> segments_;  // immutable, shared by copies
  std::vector<double> starts_;
  std::vector<double> turns_;
  std::vector<Vec2> seg_lo_, seg_hi_;
  Vec2 lo_ = Vec2::Zero(), hi_ = Vec2::Zero();
  double total_length_ = 0.0;
};

/// Length of the path of the centre of a disc of radius `offset` rolling round the outside of
/// the closed outline (the tool-centre path of one lap, mm): the outline offset outwards, with
/// arcs of radius `offset` round convex vertices and the offset cut short where it would come
/// closer than `offset` to the outline (inside corners, where the disc touches two walls).
/// Sampled every `step` mm.
double offset_path_length(const Contour& c, double offset, double step = 0.25);

/// Corner turn angles smaller than this are treated as a smooth joint (rad).
inline constexpr double kSmoothJointTolerance = 1e-9;

// ---- Segment types ------------------------------------------------------------------------

/// Straight segment from a to b.
class LineSegment final : public Segment {
 public:
  LineSegment(const Vec2& a, const Vec2& b);
  double length() const override { return length_; }
  double param_begin() const override { return 0.0; }
  double param_end() const override { return length_; }
  void eval(double tau, Vec2& p, Vec2& t, double& curvature) const override;
  double arc_of_param(double tau) const override { return tau; }
  double param_of_arc(double u) const override { return u; }
  Foot foot(const Vec2& q, double hint) const override;
  void bounds(Vec2& lo, Vec2& hi) const override;
  Vec2 start() const { return a_; }
  Vec2 end() const { return a_ + length_ * dir_; }

 private:
  Vec2 a_, dir_;
  double length_;
};

/// Circular arc about `centre` of radius r from angle phi0, sweeping `sweep` rad (> 0 counter-
/// clockwise, i.e. a left turn; the signed curvature is sign(sweep)/r).
class ArcSegment final : public Segment {
 public:
  ArcSegment(const Vec2& centre, double radius, double phi0, double sweep);
  double length() const override { return radius_ * std::abs(sweep_); }
  double param_begin() const override { return 0.0; }
  double param_end() const override { return length(); }
  void eval(double tau, Vec2& p, Vec2& t, double& curvature) const override;
  double arc_of_param(double tau) const override { return tau; }
  double param_of_arc(double u) const override { return u; }
  Foot foot(const Vec2& q, double hint) const override;
  void bounds(Vec2& lo, Vec2& hi) const override;
  Vec2 centre() const { return centre_; }
  double radius() const { return radius_; }
  double sweep() const { return sweep_; }  ///< signed, > 0 counter-clockwise

 private:
  Vec2 centre_;
  double radius_, phi0_, sweep_, sign_;
};

/// The workpiece edge of Appendix E.1: the tool centre path c(x) = (x, A·sin(2πx/P)) is a
/// perfect sine and the edge is its offset by the tool radius r towards the object (the +y
/// side): e(x) = c(x) + r·n_L(x), n_L the left unit normal of c. Runs from x0 to x1 (x
/// increasing, object on the left = above). Needs r·max|κ_c| < 1 (a regular offset).
class SineOffsetSegment final : public Segment {
 public:
  SineOffsetSegment(double amplitude, double period, double tool_radius, double x0, double x1);
  double length() const override { return length_; }
  double param_begin() const override { return x0_; }
  double param_end() const override { return x1_; }
  /// Edge point, unit tangent and curvature at path parameter x.
  void eval(double x, Vec2& p, Vec2& t, double& curvature) const override;
  /// Arc length of the edge from x0 to x, and its inverse.
  double arc_of_param(double x) const override;
  double param_of_arc(double u) const override;
  Foot foot(const Vec2& q, double hint) const override;
  void bounds(Vec2& lo, Vec2& hi) const override;

  /// Curvature of the tool-centre path c at x (signed, left turn > 0).
  double path_curvature(double x) const;
  /// The tool-centre path point c(x).
  Vec2 path_point(double x) const;
  /// Arc length of the edge from x0 to x by quadrature (8-point Gauss-Legendre from a table of
  /// the path's arc length every P/64): the reference the Chebyshev cells of arc_of_param()
  /// are fitted to.
  double arc_of_param_quadrature(double x) const;

 private:
  // Safeguarded Newton on g'(x) = (c − q)·c'; sn, cs: sin and cos of k·x on entry, of k at the
  // returned x on exit.
  double newton_foot(const Vec2& q, double x, double lo, double hi, bool& ok, double& sn,
                     double& cs) const;
  // eval() with sin(k·x), cos(k·x) given.
  void eval_trig(double x, double sn, double cs, Vec2& p, Vec2& t, double& curvature) const;
  Foot foot_trig(const Vec2& q, double x, double sn, double cs) const;
  // sin(k·x), cos(k·x) from the table below and a small rotation (no libm call).
  void trig(double x, double& sn, double& cs) const;
  double path_arc(double x) const;  // arc length of the path c from x0 to x

  double a_, k_, r_, x0_, x1_;
  double length_ = 0.0;
  double reach_ = 0.0;  // distance from c below which the foot on c is unique
  double theta0_ = 0.0;  // tangent angle of c at x0
  std::vector<double> cell_s_;  // arc length of c at the cell boundaries
  double cell_w_ = 0.0;
  // arc_of_param(): per cell of width arc_w_ (P/128) the edge arc length at its start and the
  // Chebyshev coefficients of the arc length within it (kArcCoefficients each).
  static constexpr int kArcCoefficients = 12;
  std::vector<double> arc_base_, arc_coef_;
  double arc_w_ = 0.0;
  Foot end0_, end1_;  // the feet at x0 and x1 (dist2 unset)
  // sin and cos of k·x every P/256 from x0 (Newton's starting points).
  std::vector<double> trig_sn_, trig_cs_;
  double trig_w_ = 0.0;
};

/// Full ellipse (closed by itself): centre c, semi-axes a (along the direction at angle phi)
/// and b, traversed counter-clockwise from the end of the a axis.
class EllipseSegment final : public Segment {
 public:
  EllipseSegment(const Vec2& centre, double a, double b, double phi);
  double length() const override { return length_; }
  double param_begin() const override { return 0.0; }
  double param_end() const override;
  /// Point at eccentric angle t: c + R(phi)·(a cos t, b sin t).
  void eval(double t, Vec2& p, Vec2& tan, double& curvature) const override;
  double arc_of_param(double t) const override;
  double param_of_arc(double u) const override;
  Foot foot(const Vec2& q, double hint) const override;
  void bounds(Vec2& lo, Vec2& hi) const override;

 private:

  Vec2 c_;
  double a_, b_, phi_;
  double length_ = 0.0;
  std::vector<double> cell_s_;
  double cell_w_ = 0.0;
};

}  // namespace visforce::emu
