// Closed-loop check of the chapter-6 conventions on an independent planar world: a disc tool
// on a lateral spring against a circular edge (convex: the path turns left; a circular hole:
// it turns right), a camera on a compliant mounting 55 mm ahead, the §6.3 program parsed by the
// task-language parser and run by the hybrid controller, the path log/matching/feedforward
// and the double-contact laws of the skill. The world knows nothing of the skill's formulas:
// it only moves the end effector as commanded and reports the spring force and the edge seen
// along the camera's x axis.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <cstdio>
#include <cstdlib>

#include "core/units.hpp"
#include "no_allocation.hpp"
#include "skills/contour_following.hpp"
#include "tff/hybrid_controller.hpp"
#include "tff/task_parser.hpp"

namespace visforce::skills {
namespace {

const char* kProgram = R"(TASK EXAMPLE: Planar contour following {
with task frame: variable - visual servoing
  x: velocity 25 mm/sec
  y: force 30 N
  z: velocity 0 mm/sec
  θx: velocity 0 rad/sec
  θy: velocity 0 rad/sec
  θz: track on velocities with feedforward
until relative distance > 550 mm})";

struct World {
  bool convex = true;  // disc of radius R (object inside) or hole of radius R (object outside)
  double R = 60.0;
  double r_t = 12.5;
  double k_inv = 0.09;
  double k_cam = 21.2;
  double H = 300.0;   // ee height above the plane
  // Tool-centre path radius.
  double path_radius() const { return convex ? R + r_t : R - r_t; }
  // Spring force on the tool (abs, planar) for a nominal tool centre c.
  Vec2 force(const Vec2& c) const {
    const double r = c.norm();
    const Vec2 u = c / r;
    const double pen = convex ? path_radius() - r : r - path_radius();
    if (pen <= 0.0) return Vec2::Zero();
    return (convex ? u : Vec2(-u)) * (pen / k_inv);
  }
  // The edge point on the line B + λ e nearest B.
  bool edge_on_line(const Vec2& B, const Vec2& e, double& lambda) const {
    const double b = B.dot(e);
    const double disc = b * b - B.squaredNorm() + R * R;
    if (disc < 0.0) return false;
    const double l1 = -b + std::sqrt(disc), l2 = -b - std::sqrt(disc);
    lambda = std::abs(l1) < std::abs(l2) ? l1 : l2;
    return true;
  }
  // Edge tangent in the direction of travel (object on the left).
  Vec2 tangent_at(const Vec2& p) const {
    const Vec2 u = p.normalized();
    return convex ? Vec2(-u.y(), u.x()) : Vec2(u.y(), -u.x());
  }
};

struct LoopResult {
  double max_force_error = 0.0;  // after the transient
  double mean_force = 0.0;
  bool contact_lost = false;
  double max_log_vs_tool_mm = 0.0;
  int feedforward_cycles = 0;
};

// ff_scale: 1 the skill's feedforward, 0 none (feedback only), -1 the opposite sign.
LoopResult run_loop(const World& w, double ff_scale, double v, double distance, double settle_mm = 120.0) {
  const bool use_feedforward = ff_scale != 0.0;
  tff::Program prog;
  tff::ParseError err;
  EXPECT_TRUE(tff::parse_program(kProgram, std::strlen(kProgram), prog, err)) << err.message;
  tff::SubtaskSpec spec = prog.subtasks[0];
  spec.direction(tff::Axis::x).velocity = v;
  if (!use_feedforward) spec.direction(tff::Axis::thz).feedforward = false;

  ContourVision vis;
  vis.config.k_cam = w.k_cam;
  vis.config.k_inv_tool = w.k_inv;
  vis.config.camera.c_x = 63.5;
  vis.config.camera.c_y = 63.5;
  ContourControlConfig ctl;

  // Start on the path at its lowest point heading along the travel direction.
  const double Rp = w.path_radius();
  Vec2 A(0.0, -Rp + 30.0 * w.k_inv * (w.convex ? -1.0 : 1.0) * -1.0);
  double psi = w.convex ? 0.0 : kPi;
  Mat3 R_ee_cam;
  R_ee_cam << 0, 1, 0, 1, 0, 0, 0, 0, -1;
  const Pose T_ee_cam = make_pose(R_ee_cam, Vec3(55.0, 0.0, w.H - 200.0));
  Pose T_ee_tf = make_pose(Mat3::Identity(), Vec3(0.0, 0.0, w.H));
  Twist V_prev = Twist::Zero();
  ContourSighting seen;
  double ff = 0.0;
  bool ff_valid = false;
  double s = 0.0;
  LoopResult res;
  double sum_f = 0.0;
  int n_f = 0;
  const double dt = 0.01;
  for (int k = 0; s < distance; ++k) {
    const Pose T_abs_ee = make_pose(rot_z(psi) * rot_x(kPi), Vec3(A.x(), A.y(), w.H));
    const Pose T_abs_tf = T_abs_ee * T_ee_tf;
    const Vec2 F = w.force(A);
    const Vec3 y_t = T_abs_tf.linear().col(1);
    const double F_y = F.x() * y_t.x() + F.y() * y_t.y();
    // Vision at 25 Hz.
    if (k % 4 == 0) {
      const Pose T_abs_cam = T_abs_ee * T_ee_cam;
      const Vec2 B = Vec2(T_abs_cam.translation().x(), T_abs_cam.translation().y()) + F / w.k_cam;
      const Vec2 ex(T_abs_cam.linear()(0, 0), T_abs_cam.linear()(1, 0));
      const Vec2 ey(T_abs_cam.linear()(0, 1), T_abs_cam.linear()(1, 1));
      double lambda = 0.0;
      seen.valid = w.edge_on_line(B, ex, lambda);
      if (seen.valid) {
        const Vec2 t = w.tangent_at(B + lambda * ex);
        seen.x_cam_mm = lambda;
        seen.theta_cam = std::atan2(-t.dot(ex), t.dot(ey));
        seen.age_us = 0;
        ContourImageInput in;
        in.t_us = k * 10'000;
        in.T_abs_ee = T_abs_ee;
        in.T_ee_cam = T_ee_cam;
        in.T_ee_tf = T_ee_tf;
        in.F_abs = F;
        in.F_y = F_y;
        in.v_x = V_prev(0);
        const double x_p = -lambda * vis.config.camera.f / (vis.config.camera.mu_p * -200.0);  // (6.10) inverted
        const auto coc = vis.contour_in_plane(x_p, seen.theta_cam, in, true);
        EXPECT_TRUE(coc.ok());
        path::AppendResult ar = path::AppendResult::too_close;
        if (std::abs(lambda) <= vis.config.max_log_x_cam_mm) ar = vis.log().append(coc->x, coc->y, coc->theta, in.t_us);
        if (std::getenv("LOOP_TRACE") && k % 40 == 0) std::printf("coc %.2f %.2f %.3f %s |coc| %.2f\n", coc->x, coc->y, coc->theta, path::to_string(ar), std::hypot(coc->x, coc->y));
        ContourVisionResult out;
        vis.match_and_feedforward(in, out);
        ff_valid = out.feedforward_valid;
        ff = out.omega_ff;
        // The logged path is the tool-centre path: compare the match with the true path radius.
        if (out.matched && s > 80.0)
          res.max_log_vs_tool_mm =
              std::max(res.max_log_vs_tool_mm, std::abs(Vec2(out.match.x, out.match.y).norm() - Rp));
      }
    } else {
      seen.age_us += 10'000;
    }
    tff::TaskInputs ti;
    const Vec3 F_tf = T_abs_tf.linear().transpose() * Vec3(F.x(), F.y(), 0.0);
    ti.W_tf.head<3>() = F_tf;
    ti.V_tf_cmd_prev = V_prev;
    ti.feedforward(5) = ff_scale * ff;
    ti.feedforward_valid[5] = ff_valid;
    if (ff_valid && use_feedforward) ++res.feedforward_cycles;
    const tff::ControllerOutput c = tff::compute_command(spec, ti);
    const ContourControlOutput cc = contour_control(ctl, c.V_tf_cmd, seen, T_abs_ee, T_ee_tf, T_ee_cam, dt);
    // The robot executes the end-effector twist.
    const Vec3 v_abs = T_abs_ee.linear() * cc.command.V_ee.head<3>();
    const Vec3 w_abs = T_abs_ee.linear() * cc.command.V_ee.tail<3>();
    A += dt * Vec2(v_abs.x(), v_abs.y());
    psi += dt * w_abs.z();
    T_ee_tf = cc.command.T_ee_tf_next;
    V_prev = c.V_tf_cmd;
    s += dt * std::abs(c.V_tf_cmd(0));
    if (std::getenv("LOOP_TRACE") && k % 20 == 0)
      std::printf("k %d A %.2f %.2f |A| %.2f psi %.3f th_t %.3f F %.2f xcam %.2f thc %.3f ff %.4f(%d) w1 %.3f w2 %.3f wz %.3f vy %.2f log %d\n", k, A.x(), A.y(), A.norm(), psi, std::atan2(T_abs_tf.linear()(1,0), T_abs_tf.linear()(0,0)), F_y, seen.x_cam_mm, seen.theta_cam, ff, ff_valid, cc.omega1, cc.omega2, c.V_tf_cmd(5), c.V_tf_cmd(1), vis.log().size());
    if (s > settle_mm) {
      res.max_force_error = std::max(res.max_force_error, std::abs(F_y - 30.0));
      res.contact_lost = res.contact_lost || F.norm() == 0.0;
      sum_f += F_y;
      ++n_f;
    }
  }
  res.mean_force = n_f ? sum_f / n_f : 0.0;
  return res;
}

TEST(ContourLoop, FeedforwardKeepsTheForceOnLeftAndRightTurns) {
  for (bool convex : {true, false}) {
    World w;
    w.convex = convex;
    w.R = convex ? 60.0 : 120.0;
    const LoopResult fb = run_loop(w, 0.0, 25.0, 400.0);
    const LoopResult ff = run_loop(w, 1.0, 25.0, 400.0);
    SCOPED_TRACE(convex ? "convex (left turn)" : "concave (right turn)");
    EXPECT_GT(ff.feedforward_cycles, 1000);
    EXPECT_FALSE(ff.contact_lost);
    EXPECT_LT(ff.max_force_error, 3.0) << "feedback only: " << fb.max_force_error;
    EXPECT_GT(fb.max_force_error, 2.0 * ff.max_force_error);
    EXPECT_NEAR(ff.mean_force, 30.0, 1.0);
    EXPECT_LT(ff.max_log_vs_tool_mm, 0.5) << "the corrected log lies on the tool-centre path";
  }
}

TEST(ContourLoop, WrongFeedforwardSignIsWorseThanNone) {
  // (3.8)'s sign in this setup (task z down) turns the task frame the wrong way: the force error
  // grows beyond the feedback-only one, on both turns. This is what makes the test above able to fail.
  for (bool convex : {true, false}) {
    World w;
    w.convex = convex;
    w.R = convex ? 60.0 : 120.0;
    const LoopResult fb = run_loop(w, 0.0, 25.0, 300.0);
    const LoopResult wrong = run_loop(w, -1.0, 25.0, 300.0);
    EXPECT_GT(wrong.max_force_error, 1.5 * fb.max_force_error) << (convex ? "convex" : "concave");
  }
}

TEST(ContourLoop, FasterWithFeedforwardThanWithout) {
  // At 50 mm/s round a 60 mm disc feedback alone loses contact; feedforward keeps it once the
  // log reaches the tool (the start at full speed without a log loses contact in both cases).
  World w;
  const LoopResult fb = run_loop(w, 0.0, 50.0, 700.0, 400.0);
  const LoopResult ff = run_loop(w, 1.0, 50.0, 700.0, 400.0);
  if (std::getenv("LOOP_TRACE")) std::printf("fb %g ff %g\n", fb.max_force_error, ff.max_force_error);
  EXPECT_TRUE(fb.contact_lost || fb.max_force_error > 20.0) << fb.max_force_error;
  EXPECT_FALSE(ff.contact_lost);
  EXPECT_LT(ff.max_force_error, 5.0);
}

}  // namespace
}  // namespace visforce::skills
