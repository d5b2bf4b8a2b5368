#include "skills/cruise_speed.hpp"

#include <Eigen/LU>
#include <cmath>
#include <limits>

#include "robot/joint_velocity.hpp"

namespace visforce::skills {

const char* to_string(CruiseLimit l) {
  switch (l) {
    case CruiseLimit::setpoint: return "setpoint";
    case CruiseLimit::joint_speed: return "joint_speed";
    case CruiseLimit::joint_accel: return "joint_accel";
    case CruiseLimit::curve_force: return "curve_force";
    case CruiseLimit::unseen: return "unseen";
  }
  return "unknown";
}

FeedJointRates feed_joint_rates(const Mat6& J_ee, const Pose& T_ee_tf) {
  FeedJointRates r;
  if (!J_ee.allFinite()) return r;
  const Eigen::PartialPivLU<Mat6> lu(J_ee);
  if (!(std::abs(lu.determinant()) > 1e-12)) return r;
  Twist unit_speed = Twist::Zero();
  unit_speed(0) = 1.0;
  Twist unit_turn = Twist::Zero();
  unit_turn(5) = 1.0;
  r.per_speed = lu.solve(robot::task_twist_to_ee(T_ee_tf, unit_speed));  // (A.9)
  r.per_turn = lu.solve(robot::task_twist_to_ee(T_ee_tf, unit_turn));
  r.ok = r.per_speed.allFinite() && r.per_turn.allFinite();
  return r;
}

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

double turn_at(const path::SpeedPreview& p, int i) { return static_cast<double>(p.ee_turn[i]); }

/// dφ'/ds at station i (rad/mm²), central inside, one-sided at the ends.
double turn_change(const path::SpeedPreview& p, int i) {
  if (p.n_turn < 2 || !(p.station_mm > 0.0)) return 0.0;
  const int a = i > 0 ? i - 1 : 0;
  const int b = i + 1 < p.n_turn ? i + 1 : p.n_turn - 1;
  return b > a ? (turn_at(p, b) - turn_at(p, a)) / ((b - a) * p.station_mm) : 0.0;
}

}  // namespace

double station_cap(const path::SpeedPreview& p, int i, const FeedJointRates& r, const CruiseConfig& c,
                   CruiseLimit* limit) {
  double cap = kInf;
  CruiseLimit what = CruiseLimit::setpoint;
  if (r.ok && i < p.n_turn) {
    const double turn = turn_at(p, i);
    const double change = turn_change(p, i);
    for (int j = 0; j < JointVec::RowsAtCompileTime; ++j) {
      const double rate = std::abs(r.per_speed(j) + turn * r.per_turn(j));
      if (rate > 0.0 && c.speed_share * c.qdot_max(j) / rate < cap) {
        cap = c.speed_share * c.qdot_max(j) / rate;
        what = CruiseLimit::joint_speed;
      }
      const double accel = std::abs(change * r.per_turn(j));
      if (accel > 0.0) {
        const double v = std::sqrt((1.0 - c.accel_share) * c.qddot_max(j) / accel);
        if (v < cap) {
          cap = v;
          what = CruiseLimit::joint_accel;
        }
      }
    }
  }
  if (c.force_coeff > 0.0 && i < p.n_kappa) {
    const double k = std::abs(static_cast<double>(p.kappa[i]));
    if (k > 0.0 && std::sqrt(c.force_coeff / k) < cap) {
      cap = std::sqrt(c.force_coeff / k);
      what = CruiseLimit::curve_force;
    }
  }
  if (limit != nullptr) *limit = what;
  return cap;
}

CruisePlan plan_cruise(const path::SpeedPreview& p, double travelled_mm, double v_set, const FeedJointRates& r,
                       const CruiseConfig& c) {
  CruisePlan plan;
  plan.target = v_set;
  // The tangential acceleration the joints allow where the tool is now.
  double a = c.max_accel;
  const double turn0 = p.n_turn > 0 ? turn_at(p, 0) : 0.0;
  if (r.ok) {
    for (int j = 0; j < JointVec::RowsAtCompileTime; ++j) {
      const double rate = std::abs(r.per_speed(j) + turn0 * r.per_turn(j));
      if (rate > 0.0 && c.accel_share * c.qddot_max(j) / rate < a) a = c.accel_share * c.qddot_max(j) / rate;
    }
  }
  plan.accel = a;
  const int n = p.n_kappa > p.n_turn ? p.n_kappa : p.n_turn;
  for (int i = 0; i < n; ++i) {
    const double d = i * p.station_mm - travelled_mm;
    // A station the tool has passed still binds until the next one is reached.
    if (d < -p.station_mm) continue;
    CruiseLimit what = CruiseLimit::setpoint;
    const double cap = station_cap(p, i, r, c, &what);
    if (!(cap < kInf)) continue;
    const double reach = std::sqrt(cap * cap + 2.0 * a * (d > 0.0 ? d : 0.0));
    if (reach < plan.target) {
      plan.target = reach;
      plan.limit = what;
      plan.station = i;
    }
  }
  // Beyond the known turn: the largest turn a smooth contour can ask for, either way.
  if (r.ok && c.unseen_turn > 0.0) {
    double cap = kInf;
    for (int j = 0; j < JointVec::RowsAtCompileTime; ++j) {
      const double rate = std::abs(r.per_speed(j)) + c.unseen_turn * std::abs(r.per_turn(j));
      if (rate > 0.0 && c.speed_share * c.qdot_max(j) / rate < cap) cap = c.speed_share * c.qdot_max(j) / rate;
    }
    const double d = p.n_turn * p.station_mm - travelled_mm;
    const double reach = cap < kInf ? std::sqrt(cap * cap + 2.0 * a * (d > 0.0 ? d : 0.0)) : kInf;
    if (reach < plan.target) {
      plan.target = reach;
      plan.limit = CruiseLimit::unseen;
      plan.station = p.n_turn;
    }
  }
  return plan;
}

}  // namespace visforce::skills
