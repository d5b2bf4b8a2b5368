// Steady-state errors of planar contour following (§3.2, Appendix A.6), checked by a small
// deterministic closed-loop simulation of the task frame: the system (A.32) integrated with
// RK4, the vision sensor of Fig. A.5 (25 Hz sample-and-hold with a 40 ms delay) and the tff
// hybrid controller at 100 Hz running the law (A.35) from a task spec.
#include <gtest/gtest.h>

#include <cmath>
#include <deque>

#include "core/units.hpp"
#include "tff/hybrid_controller.hpp"

namespace visforce::tff {
namespace {

struct Pose {
  double x = 0, y = 0, th = 0;  // abs pose of the task frame (mm, rad)
};

struct Errors {
  double dx = 0;   // Δx: contour position along tx relative to the tf origin (mm)
  double dth = 0;  // Δθ: contour angle relative to ty (rad)
};

// The contour a scenario follows: an arc of radius r centred at (r, 0), or a straight line
// through the origin at angle `angle` from the abs y axis (counter-clockwise).
struct Contour {
  bool arc = true;
  double r = 100.0;
  double angle = 0.0;
};

// (A.33)-(A.34) for the arc; the straight line by its own geometry.
Errors sense(const Contour& c, const Pose& p) {
  Errors e;
  if (c.arc) {
    const double L = std::hypot(p.y, c.r - p.x);
    const double gamma = kPi / 2 + p.th - std::atan2(c.r - p.x, p.y);
    e.dx = L * std::cos(gamma) - std::sqrt(c.r * c.r - L * L * std::sin(gamma) * std::sin(gamma));
    e.dth = -std::asin(L * std::sin(gamma) / c.r);
  } else {
    // Line through the origin with direction u = (−sin a, cos a); the tx axis is
    // t = (cos th, sin th). Intersection p + s t on the line: cross(p + s t, u) = 0.
    const double ux = -std::sin(c.angle), uy = std::cos(c.angle);
    const double tx = std::cos(p.th), ty = std::sin(p.th);
    const double cross_pu = p.x * uy - p.y * ux;
    const double cross_tu = tx * uy - ty * ux;
    e.dx = -cross_pu / cross_tu;
    e.dth = c.angle - p.th;
  }
  return e;
}

// Independent geometry for the arc: intersect the tx axis with the circle (nearest point)
// and take the tangent's angle there.
Errors arc_geometry(double r, const Pose& p) {
  const double tx = std::cos(p.th), ty = std::sin(p.th);
  // |p + s t - c|^2 = r^2 with c = (r, 0)
  const double qx = p.x - r, qy = p.y;
  const double b = qx * tx + qy * ty;
  const double cc = qx * qx + qy * qy - r * r;
  const double disc = b * b - cc;
  const double s1 = -b - std::sqrt(disc), s2 = -b + std::sqrt(disc);
  const double s = std::fabs(s1) < std::fabs(s2) ? s1 : s2;
  const double ix = p.x + s * tx - r, iy = p.y + s * ty;  // relative to the centre
  // The tangent for clockwise travel is (iy, −ix) / r; its angle counter-clockwise from the
  // tf's y axis (−sin th, cos th):
  const double tgx = iy / r, tgy = -ix / r;
  const double yx = -std::sin(p.th), yy = std::cos(p.th);
  const double rel = std::atan2(yx * tgy - yy * tgx, yx * tgx + yy * tgy);
  Errors e;
  e.dx = s;
  e.dth = rel;
  return e;
}

TEST(ArcSensor, BookFormulaMatchesGeometry) {
  const double r = 100.0;
  for (const Pose& p : {Pose{0, 0, 0}, Pose{-2, 5, 0.03}, Pose{1.5, 30, -0.4}, Pose{3, 60, -0.7},
                        Pose{-1, 80, -0.9}}) {
    const Errors a = sense(Contour{true, r, 0}, p);
    const Errors b = arc_geometry(r, p);
    EXPECT_NEAR(a.dx, b.dx, 1e-9) << p.x << "," << p.y << "," << p.th;
    EXPECT_NEAR(a.dth, b.dth, 1e-9) << p.x << "," << p.y << "," << p.th;
  }
}

struct Scenario {
  Contour contour;
  double v = 10.0;        // forward velocity t v_y (mm/s)
  double Kx = 1.0;        // 1/s
  double Kth = 1.0;       // 1/s (0: non-rotating task frame)
  bool curvature_ff = false;  // (3.8)
  bool tangent_ff = false;    // (3.4)
  double seconds = 40.0;
};

struct SimResult {
  Errors last;       // true errors at the end
  Errors max_late;   // largest |error| over the last 5 s (to prove it is a steady state)
  Errors min_late;
};

SimResult simulate(const Scenario& sc) {
  // The task: x vision (feature distance), y velocity, θz vision (feature angle), with
  // feedforward where asked. The feature reported is the task frame relative to the contour
  // (−Δx, −Δθ), so that Table 3.1's K (0 − m) is (A.35)'s K Δ.
  SubtaskSpec s;
  s.direction(Axis::x) = vision_direction(Axis::x, 0.0, false, sc.Kx);
  s.direction(Axis::y) = velocity_direction(sc.v);
  if (sc.Kth > 0) {
    s.direction(Axis::thz) = vision_direction(Axis::thz, 0.0, false, sc.Kth);
  }
  s.direction(Axis::x).feedforward = sc.tangent_ff;
  s.direction(Axis::thz).feedforward = sc.curvature_ff;

  constexpr double kDt = 1e-3;          // integration step
  constexpr int kControlEvery = 10;     // 100 Hz
  constexpr int kVisionEvery = 40;      // 25 Hz
  constexpr int kVisionDelay = 40;      // 40 ms
  Pose p;
  Twist V = Twist::Zero();
  std::deque<Errors> history;  // true errors, one per ms, for the delay
  Errors held;                 // zero-order hold output of the sensor
  TaskInputs in;
  SimResult res;
  res.max_late = Errors{-1e9, -1e9};
  res.min_late = Errors{1e9, 1e9};
  const int steps = static_cast<int>(sc.seconds / kDt);
  for (int k = 0; k <= steps; ++k) {
    const Errors now = sense(sc.contour, p);
    history.push_back(now);
    if (history.size() > kVisionDelay + 1) history.pop_front();
    if (k % kVisionEvery == 0) held = history.front();  // sampled 40 ms ago (or at start)
    if (k % kControlEvery == 0) {
      in.feature[index(Axis::x)] = {-held.dx, true, 0};
      in.feature[index(Axis::thz)] = {-held.dth, true, 0};
      in.V_tf_cmd_prev = V;
      if (sc.curvature_ff) {
        in.feedforward[index(Axis::thz)] = curvature_feedforward(sc.v, -1.0 / sc.contour.r);
        in.feedforward_valid[index(Axis::thz)] = true;
      }
      if (sc.tangent_ff) {
        // Contour angle from the direction of motion (ty) towards tx: −Δθ.
        in.feedforward[index(Axis::x)] = tangent_feedforward(sc.v, -held.dth);
        in.feedforward_valid[index(Axis::x)] = true;
      }
      V = compute_command(s, in).V_tf_cmd;
    }
    if (k * kDt > sc.seconds - 5.0) {
      res.max_late.dx = std::max(res.max_late.dx, now.dx);
      res.max_late.dth = std::max(res.max_late.dth, now.dth);
      res.min_late.dx = std::min(res.min_late.dx, now.dx);
      res.min_late.dth = std::min(res.min_late.dth, now.dth);
    }
    res.last = now;
    // (A.32) with RK4 over one step; the commanded twist is constant in between.
    auto f = [&](const Pose& q) {
      return Pose{std::cos(q.th) * V[0] - std::sin(q.th) * V[1],
                  std::sin(q.th) * V[0] + std::cos(q.th) * V[1], V[5]};
    };
    auto add = [](const Pose& a, const Pose& b, double h) {
      return Pose{a.x + h * b.x, a.y + h * b.y, a.th + h * b.th};
    };
    const Pose k1 = f(p), k2 = f(add(p, k1, kDt / 2)), k3 = f(add(p, k2, kDt / 2)),
               k4 = f(add(p, k3, kDt));
    p = Pose{p.x + kDt / 6 * (k1.x + 2 * k2.x + 2 * k3.x + k4.x),
             p.y + kDt / 6 * (k1.y + 2 * k2.y + 2 * k3.y + k4.y),
             p.th + kDt / 6 * (k1.th + 2 * k2.th + 2 * k3.th + k4.th)};
  }
  return res;
}

struct ArcCase {
  double v, r, Kx, Kth;
};

// The exact steady state, independently of the simulation: the task frame keeps a fixed pose
// relative to the arc, so it turns about the centre C with ω and its velocity is
// perpendicular to the line from its origin A to C. With L = |AC| and γ of (A.34) (AC is
// (cos γ, −sin γ) in tf): v_x = v_y tan γ and ω = −v_y / (L cos γ); (A.35) and (A.33) close
// the system  K_θ Δθ(L, γ) = −v / (L cos γ),  K_x Δx(L, γ) = v tan γ.
Errors exact_steady_state(const ArcCase& c) {
  auto residual = [&](double L, double g, double out[2]) {
    const double dth = -std::asin(L * std::sin(g) / c.r);
    const double dx = L * std::cos(g) - std::sqrt(c.r * c.r - L * L * std::sin(g) * std::sin(g));
    out[0] = c.Kth * dth + c.v / (L * std::cos(g));
    out[1] = c.Kx * dx - c.v * std::tan(g);
  };
  double L = c.r + c.v * c.v / (c.r * c.Kth * c.Kx);
  double g = c.v / (c.r * c.Kth);
  for (int it = 0; it < 60; ++it) {
    double f[2], fl[2], fg[2];
    const double h = 1e-7;
    residual(L, g, f);
    residual(L + h, g, fl);
    residual(L, g + h, fg);
    const double a = (fl[0] - f[0]) / h, b = (fg[0] - f[0]) / h;
    const double cc = (fl[1] - f[1]) / h, d = (fg[1] - f[1]) / h;
    const double det = a * d - b * cc;
    L -= (d * f[0] - b * f[1]) / det;
    g -= (-cc * f[0] + a * f[1]) / det;
  }
  Errors e;
  e.dth = -std::asin(L * std::sin(g) / c.r);
  e.dx = L * std::cos(g) - std::sqrt(c.r * c.r - L * L * std::sin(g) * std::sin(g));
  return e;
}

class ArcSteadyState : public ::testing::TestWithParam<ArcCase> {};

Scenario arc_scenario(const ArcCase& c, bool feedforward) {
  Scenario sc;
  sc.contour = Contour{true, c.r, 0};
  sc.v = c.v;
  sc.Kx = c.Kx;
  sc.Kth = c.Kth;
  sc.curvature_ff = feedforward;
  sc.seconds = 30.0 / std::min(c.Kx, c.Kth) + 10.0;
  return sc;
}

TEST_P(ArcSteadyState, SimulationReachesTheExactSteadyState) {
  const ArcCase c = GetParam();
  const SimResult r = simulate(arc_scenario(c, false));
  const Errors exact = exact_steady_state(c);
  EXPECT_NEAR(r.last.dth, exact.dth, 1e-6 * std::fabs(exact.dth));
  EXPECT_NEAR(r.last.dx, exact.dx, 1e-6 * std::fabs(exact.dx));
  // A steady state: no drift over the last seconds.
  EXPECT_LT(r.max_late.dth - r.min_late.dth, 1e-6 * std::fabs(exact.dth));
  EXPECT_LT(r.max_late.dx - r.min_late.dx, 1e-6 * std::fabs(exact.dx));
}

TEST_P(ArcSteadyState, ErrorsMatchEquations35And36) {
  const ArcCase c = GetParam();
  const double dth_ss = -c.v / (c.r * c.Kth);            // (3.5)
  const double dx_ss = c.v * c.v / (c.r * c.Kth * c.Kx);  // (3.6)
  const SimResult r = simulate(arc_scenario(c, false));
  // The book's equations linearise in Δθ: within 2 % while |Δθ| <= 0.1 rad.
  if (std::fabs(dth_ss) <= 0.1) {
    EXPECT_NEAR(r.last.dth, dth_ss, 0.02 * std::fabs(dth_ss));
    EXPECT_NEAR(r.last.dx, dx_ss, 0.02 * std::fabs(dx_ss));
  } else {
    EXPECT_NEAR(r.last.dth, dth_ss, 0.05 * std::fabs(dth_ss));
    EXPECT_NEAR(r.last.dx, dx_ss, 0.05 * std::fabs(dx_ss));
  }
}

TEST_P(ArcSteadyState, CurvatureFeedforwardRemovesBothErrors) {
  const SimResult r = simulate(arc_scenario(GetParam(), true));  // (3.8)
  EXPECT_NEAR(r.last.dth, 0.0, 1e-6);
  EXPECT_NEAR(r.last.dx, 0.0, 1e-4);
}

INSTANTIATE_TEST_SUITE_P(Book, ArcSteadyState,
                         ::testing::Values(ArcCase{10.0, 100.0, 1.0, 1.0},  // Fig. 3.10
                                           ArcCase{10.0, 100.0, 1.0, 2.0},  // Fig. 3.11
                                           ArcCase{20.0, 100.0, 1.0, 1.0},  // Fig. A.8
                                           ArcCase{25.0, 250.0, 2.0, 3.0}));

TEST(StraightLine, NonRotatingTaskFrameHasTheSteadyStateOfEq33) {
  for (double angle : {0.1, -0.2, 0.3}) {
    Scenario sc;
    sc.contour = Contour{false, 0, angle};
    sc.v = 10.0;
    sc.Kx = 1.5;
    sc.Kth = 0.0;  // θz is a velocity direction with 0 rad/s
    sc.seconds = 30.0;
    const SimResult r = simulate(sc);
    // (3.3), the contour angle measured from ty counter-clockwise (the sense of Δθ in (A.33)).
    const double dx_ss = -sc.v * std::tan(angle) / sc.Kx;
    EXPECT_NEAR(r.last.dx, dx_ss, 0.02 * std::fabs(dx_ss)) << "angle " << angle;
    EXPECT_NEAR(r.last.dth, angle, 1e-12);  // the frame does not rotate
  }
}

TEST(StraightLine, TangentFeedforwardRemovesTheErrorOfEq33) {
  Scenario sc;
  sc.contour = Contour{false, 0, 0.25};
  sc.Kth = 0.0;
  sc.tangent_ff = true;  // (3.4)
  sc.seconds = 30.0;
  const SimResult r = simulate(sc);
  EXPECT_NEAR(r.last.dx, 0.0, 1e-6);
}

TEST(StraightLine, RotatingTaskFrameAlignsAndRemovesTheError) {
  Scenario sc;
  sc.contour = Contour{false, 0, 0.3};
  sc.seconds = 40.0;
  const SimResult r = simulate(sc);  // §3.2.3
  EXPECT_NEAR(r.last.dth, 0.0, 1e-6);
  EXPECT_NEAR(r.last.dx, 0.0, 1e-5);
}

}  // namespace
}  // namespace visforce::tff
