#include "hand_eye.hpp"

#include <Eigen/SVD>
#include <array>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "core/least_squares.hpp"

namespace visforce::calib {

namespace {

Mat3 nearest_rotation(const Mat3& M) {
  const Eigen::JacobiSVD<Mat3> svd(M, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Mat3 D = Mat3::Identity();
  if ((svd.matrixU() * svd.matrixV().transpose()).determinant() < 0) D(2, 2) = -1;
  return svd.matrixU() * D * svd.matrixV().transpose();
}

// Solves a normal-equation system after scaling it to unit diagonal, so that the pivot test
// measures the conditioning of the problem and not the units of its columns.
template <int K>
Result<Eigen::Matrix<double, K, 1>, FitError> solve_scaled(const Eigen::Matrix<double, K, K>& A,
                                                            const Eigen::Matrix<double, K, 1>& b, double rel_tol) {
  Eigen::Matrix<double, K, 1> d;
  for (int i = 0; i < K; ++i) {
    if (!(A(i, i) > 0.0)) return FitError::degenerate;
    d(i) = 1.0 / std::sqrt(A(i, i));
  }
  const Eigen::Matrix<double, K, K> As = d.asDiagonal() * A * d.asDiagonal();
  const Eigen::Matrix<double, K, 1> bs = d.asDiagonal() * b;
  auto x = solve_spd<K>(As, bs, rel_tol);
  if (!x) return x;
  return Eigen::Matrix<double, K, 1>(d.asDiagonal() * (*x));
}

constexpr int kParams = 10;  // αx αy αz Tx Ty Tz f Cx Cy κ1
using Params = Eigen::Matrix<double, kParams, 1>;

struct Problem {
  const std::vector<Vec3>* points;
  const std::vector<CalibSample>* samples;
  double mu;
};

// Tsai's residual in pixels: the measured (distorted) image point with the radial correction
// applied, minus the projection of the point (undistorted). (3.22), Tsai's model of §3.9.3
void residual(const Problem& pb, const Params& q, std::size_t i, double& rx, double& ry) {
  const Mat3 R = rotation_from_angles(q.segment<3>(0));
  const Vec3 pc = R * (*pb.points)[i] + q.segment<3>(3);
  const double f = q(6), cx = q(7), cy = q(8), k1 = q(9);
  const CalibSample& s = (*pb.samples)[i];
  const double xd = (s.u - cx) * pb.mu, yd = (s.v - cy) * pb.mu;
  const double r2 = xd * xd + yd * yd;
  rx = (xd * (1 + k1 * r2) - f * pc.x() / pc.z()) / pb.mu;
  ry = (yd * (1 + k1 * r2) - f * pc.y() / pc.z()) / pb.mu;
}

double cost(const Problem& pb, const Params& q) {
  double c = 0;
  for (std::size_t i = 0; i < pb.points->size(); ++i) {
    double rx, ry;
    residual(pb, q, i, rx, ry);
    c += rx * rx + ry * ry;
  }
  return c;
}

}  // namespace

std::vector<Vec3> relative_points(const std::vector<CalibSample>& samples, const Vec3& point_abs) {
  std::vector<Vec3> out;
  out.reserve(samples.size());
  for (const CalibSample& s : samples) {
    const Mat3 R = rotation_from_angles(s.ee_pose.tail<3>());
    out.push_back(R.transpose() * (point_abs - s.ee_pose.head<3>()));  // (3.25)
  }
  return out;
}

Vec2 project_point(const CalibResult& cal, double mu_p, const Vec3& P_ee) {
  const Vec3 pc = cal.R * P_ee + cal.T;
  const double xu = cal.f * pc.x() / pc.z(), yu = cal.f * pc.y() / pc.z();
  // Invert X_u = X_d (1 + κ1 r²) by fixed-point iteration (κ1 small).
  double xd = xu, yd = yu;
  for (int k = 0; k < 20 && cal.kappa1 != 0.0; ++k) {
    const double r2 = xd * xd + yd * yd;
    xd = xu / (1 + cal.kappa1 * r2);
    yd = yu / (1 + cal.kappa1 * r2);
  }
  return Vec2(cal.c_x + xd / mu_p, cal.c_y + yd / mu_p);
}

CalibResult calibrate_hand_eye(const std::vector<CalibSample>& samples, const CalibOptions& o) {
  const int n = static_cast<int>(samples.size());
  if (n < 8) throw CalibError("need at least 8 poses, got " + std::to_string(n));
  if (n > kMaxCalibrationPoses) throw CalibError("more than " + std::to_string(kMaxCalibrationPoses) + " poses");
  if (!(o.mu_p > 0)) throw CalibError("pixel size mu_p must be positive");
  const std::vector<Vec3> P = relative_points(samples, o.point_abs);  // (3.23)-(3.25)
  const double mu = o.mu_p;

  // Stage 1: Tsai's linear system for L = [s_x r1, s_x r2, s_x r3, s_x T_x, r4, r5, r6] / T_y.
  NormalEquations<7> ne;
  for (int i = 0; i < n; ++i) {
    const double xd = (samples[static_cast<std::size_t>(i)].u - o.c_x0) * mu;
    const double yd = (samples[static_cast<std::size_t>(i)].v - o.c_y0) * mu;
    const Vec3& p = P[static_cast<std::size_t>(i)];
    Eigen::Matrix<double, 7, 1> row;
    row << yd * p.x(), yd * p.y(), yd * p.z(), yd, -xd * p.x(), -xd * p.y(), -xd * p.z();
    ne.add(row, xd);
  }
  const auto L = solve_scaled<7>(ne.ata(), ne.atb(), 1e-10);
  if (!L) {
    throw CalibError(
        "degenerate pose set: the calibration point's positions relative to the end effector are (nearly) "
        "coplanar or collinear; vary the end-effector height and orientation over the workspace (Fig. 3.36)");
  }
  const auto& l = *L;
  const double ty_abs = 1.0 / std::sqrt(l(4) * l(4) + l(5) * l(5) + l(6) * l(6));
  const double sx = ty_abs * std::sqrt(l(0) * l(0) + l(1) * l(1) + l(2) * l(2));
  // Sign of T_y from the point furthest from the image centre.
  int far = 0;
  double best = -1;
  for (int i = 0; i < n; ++i) {
    const double d = std::hypot(samples[static_cast<std::size_t>(i)].u - o.c_x0, samples[static_cast<std::size_t>(i)].v - o.c_y0);
    if (d > best) {
      best = d;
      far = i;
    }
  }
  Mat3 R;
  double tx = 0, ty = ty_abs;
  for (int attempt = 0; attempt < 2; ++attempt) {
    R.row(0) = Vec3(l(0), l(1), l(2)).transpose() * ty / sx;
    R.row(1) = Vec3(l(4), l(5), l(6)).transpose() * ty;
    tx = l(3) * ty / sx;
    const Vec3& p = P[static_cast<std::size_t>(far)];
    const double xc = R.row(0).dot(p) + tx, yc = R.row(1).dot(p) + ty;
    const double xd = samples[static_cast<std::size_t>(far)].u - o.c_x0, yd = samples[static_cast<std::size_t>(far)].v - o.c_y0;
    if ((xc * xd >= 0) && (yc * yd >= 0)) break;
    ty = -ty_abs;
  }
  R.row(2) = R.row(0).cross(R.row(1));
  R = nearest_rotation(R);

  // Stage 2: f and T_z, linear: Y_d (r7 x + r8 y + r9 z + T_z) = f (r4 x + r5 y + r6 z + T_y).
  auto solve_f_tz = [&](const Mat3& Rr, double& f, double& tz) {
    Eigen::Matrix2d A = Eigen::Matrix2d::Zero();
    Eigen::Vector2d b = Eigen::Vector2d::Zero();
    for (int i = 0; i < n; ++i) {
      const Vec3& p = P[static_cast<std::size_t>(i)];
      const double xd = (samples[static_cast<std::size_t>(i)].u - o.c_x0) * mu;
      const double yd = (samples[static_cast<std::size_t>(i)].v - o.c_y0) * mu;
      const double xc = Rr.row(0).dot(p) + tx, yc = Rr.row(1).dot(p) + ty, w = Rr.row(2).dot(p);
      for (const auto& [c, d] : {std::pair{yc, yd}, std::pair{xc, xd}}) {
        const Eigen::Vector2d row(c, -d);
        A += row * row.transpose();
        b += row * (w * d);
      }
    }
    const auto x = solve_scaled<2>(A, b, 1e-9);
    if (!x) return false;
    f = (*x)(0);
    tz = (*x)(1);
    return true;
  };
  double f = 0, tz = 0;
  if (!solve_f_tz(R, f, tz)) {
    throw CalibError(
        "degenerate pose set: f and T_z cannot be separated (all views at the same depth); vary the distance "
        "between camera and calibration point");
  }
  if (f < 0) {
    const Mat3 S = Eigen::Vector3d(1, 1, -1).asDiagonal();
    R = S * R * S;  // change the signs of r3, r6, r7, r8 (Tsai)
    if (!solve_f_tz(R, f, tz) || f <= 0) throw CalibError("calibration failed: no positive focal length");
  }

  // Stage 3: Levenberg–Marquardt on all parameters.
  Problem pb{&P, &samples, mu};
  Params q;
  q << angles_from_rotation(R), tx, ty, tz, f, o.c_x0, o.c_y0, 0.0;
  std::array<bool, kParams> free{};
  for (int k = 0; k < 7; ++k) free[static_cast<std::size_t>(k)] = true;
  free[7] = free[8] = o.refine_centre;
  free[9] = o.estimate_kappa1;
  CalibResult r;
  r.s_x_linear = sx;
  r.rms_px_linear = std::sqrt(cost(pb, q) / (2.0 * n));
  double lambda = 1e-3;
  double c = cost(pb, q);
  Eigen::Matrix<double, kParams, kParams> jtj_last = Eigen::Matrix<double, kParams, kParams>::Identity();
  int it = 0;
  for (; it < o.max_iterations; ++it) {
    Eigen::Matrix<double, kParams, kParams> JtJ = Eigen::Matrix<double, kParams, kParams>::Zero();
    Params Jtr = Params::Zero();
    Params step;
    for (int k = 0; k < kParams; ++k) step(k) = k < 3 ? 1e-7 : (k == 9 ? 1e-9 : 1e-6 * std::max(1.0, std::fabs(q(k))));
    for (std::size_t i = 0; i < P.size(); ++i) {
      double rx, ry;
      residual(pb, q, i, rx, ry);
      Eigen::Matrix<double, 2, kParams> J = Eigen::Matrix<double, 2, kParams>::Zero();
      for (int k = 0; k < kParams; ++k) {
        if (!free[static_cast<std::size_t>(k)]) continue;
        Params qp = q, qm = q;
        qp(k) += step(k);
        qm(k) -= step(k);
        double rxp, ryp, rxm, rym;
        residual(pb, qp, i, rxp, ryp);
        residual(pb, qm, i, rxm, rym);
        J(0, k) = (rxp - rxm) / (2 * step(k));
        J(1, k) = (ryp - rym) / (2 * step(k));
      }
      JtJ += J.transpose() * J;
      Jtr += J.transpose() * Eigen::Vector2d(rx, ry);
    }
    for (int k = 0; k < kParams; ++k) {
      if (!free[static_cast<std::size_t>(k)]) {
        JtJ.row(k).setZero();
        JtJ.col(k).setZero();
        JtJ(k, k) = 1.0;
        Jtr(k) = 0.0;
      }
    }
    jtj_last = JtJ;
    bool improved = false;
    for (int tries = 0; tries < 12 && !improved; ++tries) {
      Eigen::Matrix<double, kParams, kParams> A = JtJ;
      for (int k = 0; k < kParams; ++k) A(k, k) *= (1.0 + lambda);
      const auto dq = solve_scaled<kParams>(A, Params(-Jtr), 1e-14);
      if (!dq) {
        lambda *= 10;
        continue;
      }
      const Params qn = q + *dq;
      const double cn = cost(pb, qn);
      if (cn < c) {
        const double rel = (c - cn) / std::max(c, 1e-300);
        q = qn;
        c = cn;
        lambda = std::max(lambda * 0.3, 1e-12);
        improved = true;
        if (rel < 1e-12) it = o.max_iterations;  // converged
      } else {
        lambda *= 10;
      }
    }
    if (!improved) break;
  }
  // The parameters must be determined by the data (a near-singular JᵀJ means they are not).
  if (!solve_scaled<kParams>(jtj_last, Params::Zero(), 1e-12)) {
    throw CalibError("degenerate pose set: the camera parameters are not determined by these poses");
  }
  r.iterations = std::min(it, o.max_iterations);
  r.angles = q.segment<3>(0);
  r.R = rotation_from_angles(r.angles);
  r.T = q.segment<3>(3);
  r.f = q(6);
  r.c_x = q(7);
  r.c_y = q(8);
  r.kappa1 = q(9);
  r.poses = n;
  r.T_ee_cam = make_pose(r.R, r.T).inverse() * make_pose(rot_x(3.14159265358979323846), Vec3::Zero());  // (3.27)
  double mx = 0;
  for (std::size_t i = 0; i < P.size(); ++i) {
    double rx, ry;
    residual(pb, q, i, rx, ry);
    mx = std::max(mx, std::hypot(rx, ry));
  }
  r.rms_px = std::sqrt(c / (2.0 * n));
  r.max_px = mx;
  return r;
}

CalibData parse_calibration_csv(const std::string& text) {
  CalibData d;
  std::istringstream in(text);
  std::string line;
  int lineno = 0;
  bool header = false;
  auto trim = [](std::string s) {
    const auto a = s.find_first_not_of(" \t\r");
    const auto b = s.find_last_not_of(" \t\r");
    return a == std::string::npos ? std::string() : s.substr(a, b - a + 1);
  };
  auto split = [&](const std::string& s) {
    std::vector<std::string> f;
    std::string cur;
    std::istringstream ss(s);
    while (std::getline(ss, cur, ',')) f.push_back(trim(cur));
    return f;
  };
  auto number = [&](const std::string& s, const char* what) {
    std::size_t used = 0;
    double v = 0;
    try {
      v = std::stod(s, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != s.size() || s.empty() || !std::isfinite(v)) {
      throw CalibError("line " + std::to_string(lineno) + ": " + what + " '" + s + "' is not a number");
    }
    return v;
  };
  while (std::getline(in, line)) {
    ++lineno;
    const std::string t = trim(line);
    if (t.empty()) continue;
    if (t[0] == '#') {
      const std::string c = trim(t.substr(1));
      if (c.rfind("point:", 0) == 0) {
        const auto f = split(trim(c.substr(6)));
        if (f.size() != 3) throw CalibError("line " + std::to_string(lineno) + ": '# point:' needs X,Y,Z");
        d.point_abs = Vec3(number(f[0], "X"), number(f[1], "Y"), number(f[2], "Z"));
        d.has_point = true;
      }
      continue;
    }
    const auto f = split(t);
    if (!header) {
      const std::vector<std::string> want = {"x", "y", "z", "alpha_x", "alpha_y", "alpha_z", "u", "v"};
      if (f != want) {
        throw CalibError("line " + std::to_string(lineno) + ": expected the header x,y,z,alpha_x,alpha_y,alpha_z,u,v");
      }
      header = true;
      continue;
    }
    if (f.size() != 8) {
      throw CalibError("line " + std::to_string(lineno) + ": expected 8 values, got " + std::to_string(f.size()));
    }
    CalibSample s;
    static const char* names[] = {"x", "y", "z", "alpha_x", "alpha_y", "alpha_z", "u", "v"};
    for (int k = 0; k < 6; ++k) s.ee_pose(k) = number(f[static_cast<std::size_t>(k)], names[k]);
    s.u = number(f[6], "u");
    s.v = number(f[7], "v");
    d.samples.push_back(s);
    if (d.samples.size() > static_cast<std::size_t>(kMaxCalibrationPoses)) {
      throw CalibError("more than " + std::to_string(kMaxCalibrationPoses) + " poses");
    }
  }
  if (!header) throw CalibError("no header line x,y,z,alpha_x,alpha_y,alpha_z,u,v");
  return d;
}

std::string format_calibration(const CalibResult& r) {
  char buf[256];
  std::string s = "*****\n";
  std::snprintf(buf, sizeof buf, "f = %.3f\nc_x = %.1f ; c_y = %.1f\n", r.f, r.c_x, r.c_y);
  s += buf;
  s += "vision_sensor_frame :\nR = [\n";
  for (int i = 0; i < 3; ++i) {
    std::snprintf(buf, sizeof buf, "%9.5f %9.5f %9.5f\n", r.R(i, 0), r.R(i, 1), r.R(i, 2));
    s += buf;
  }
  s += "]\nT = [\n";
  for (int i = 0; i < 3; ++i) {
    std::snprintf(buf, sizeof buf, "%.5e\n", r.T(i));
    s += buf;
  }
  s += "]\n*****\n";
  s += "ee_cam_H (3.27) =\n";
  const Eigen::Matrix4d H = r.T_ee_cam.matrix();
  for (int i = 0; i < 4; ++i) {
    std::snprintf(buf, sizeof buf, "%10.5f %10.5f %10.5f %11.4f\n", H(i, 0), H(i, 1), H(i, 2), H(i, 3));
    s += buf;
  }
  std::snprintf(buf, sizeof buf,
                "alpha: %.6f %.6f %.6f\nkappa1: %.6g\nposes: %d\nrms_px: %.4f\nmax_px: %.4f\nrms_px_linear: %.4f\n"
                "s_x_linear: %.5f\niterations: %d\n",
                r.angles(0), r.angles(1), r.angles(2), r.kappa1, r.poses, r.rms_px, r.max_px, r.rms_px_linear,
                r.s_x_linear, r.iterations);
  s += buf;
  return s;
}

}  // namespace visforce::calib
