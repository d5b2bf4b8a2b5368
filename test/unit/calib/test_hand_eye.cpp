// Hand-eye calibration (§3.9.5–3.9.6) on synthetic data from a known camera: the E.3
// calibration as truth, 100 poses spread over the workspace, 0.1 px noise.
#include <gtest/gtest.h>

#include <Eigen/SVD>
#include <cmath>
#include <random>
#include <sstream>

#include "hand_eye.hpp"

namespace visforce::calib {
namespace {

struct Truth {
  Mat3 R;
  Vec3 T{51.178, -1.877, 218.613};
  double f = 6.146, cx = 255.9, cy = 256.0, mu = 0.011;
  Truth() {
    Mat3 M;
    M << -0.01923, 0.99979, -0.00634, 0.99981, 0.01928, 0.00173, 0.00185, -0.00630, -0.99997;
    const Eigen::JacobiSVD<Mat3> svd(M, Eigen::ComputeFullU | Eigen::ComputeFullV);
    R = svd.matrixU() * svd.matrixV().transpose();
  }
};

const Vec3 kPoint(500.0, 100.0, -50.0);

// `fixed_depth`: every view at the same depth and orientation (a degenerate, coplanar set).
std::vector<CalibSample> synthesise(int n, double noise, unsigned seed, bool fixed_depth = false) {
  const Truth t;
  std::mt19937 gen(seed);
  std::uniform_real_distribution<double> uv(80.0, 430.0), depth(150.0, 300.0), tilt(-0.15, 0.15), turn(-0.5, 0.5);
  std::normal_distribution<double> px(0.0, noise > 0 ? noise : 1.0);
  std::vector<CalibSample> out;
  for (int i = 0; i < n; ++i) {
    const double u = uv(gen), v = uv(gen), z = fixed_depth ? 220.0 : depth(gen);
    const Vec3 alpha = fixed_depth ? Vec3(0.0, 0.0, 0.3) : Vec3(tilt(gen), tilt(gen), turn(gen));
    const Vec3 Pt((u - t.cx) * t.mu * z / t.f, (v - t.cy) * t.mu * z / t.f, z);  // Tsai camera frame
    const Vec3 Pee = t.R.transpose() * (Pt - t.T);
    const Mat3 Rabs = rotation_from_angles(alpha);
    CalibSample s;
    s.ee_pose << kPoint - Rabs * Pee, alpha;
    s.u = u + (noise > 0 ? px(gen) : 0.0);
    s.v = v + (noise > 0 ? px(gen) : 0.0);
    out.push_back(s);
  }
  return out;
}

TEST(HandEye, RelativePointsFollowFromTheInversePose) {
  const auto samples = synthesise(5, 0.0, 1);
  const auto P = relative_points(samples, kPoint);
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const Pose H = pose_from_xyz_angles(samples[i].ee_pose);
    EXPECT_TRUE((H * P[i]).isApprox(kPoint, 1e-9));  // (3.23)
  }
}

TEST(HandEye, RecoversTheE3CameraFromNoisyData) {
  const Truth t;
  const auto samples = synthesise(100, 0.1, 7);
  CalibOptions o;
  o.point_abs = kPoint;
  const CalibResult r = calibrate_hand_eye(samples, o);
  std::printf("  f %.4f (true 6.146), C (%.2f, %.2f), T (%.3f %.3f %.3f), rms %.3f px, linear rms %.3f px\n", r.f, r.c_x,
              r.c_y, r.T.x(), r.T.y(), r.T.z(), r.rms_px, r.rms_px_linear);
  EXPECT_NEAR(r.f, t.f, 0.01 * t.f);
  EXPECT_LT((r.T - t.T).norm(), 1.0);
  EXPECT_LT((r.R - t.R).cwiseAbs().maxCoeff(), 2e-3);
  EXPECT_NEAR(r.c_x, t.cx, 2.0);
  EXPECT_NEAR(r.c_y, t.cy, 2.0);
  EXPECT_NEAR(r.rms_px, 0.1, 0.03);
  EXPECT_NEAR(r.s_x_linear, 1.0, 0.02);
  // ^ee_cam H (3.27): the camera z axis points into the camera, away from the scene; a scene
  // point has negative camera z and projects to its measured pixel.
  const auto P = relative_points(samples, kPoint);
  const Vec3 Pcam = r.T_ee_cam.inverse() * P[0];
  EXPECT_LT(Pcam.z(), 0.0);
  const Vec2 uv = project_point(r, 0.011, P[0]);
  EXPECT_NEAR(uv.x(), samples[0].u, 0.5);
  EXPECT_NEAR(uv.y(), samples[0].v, 0.5);
  // The formatted result has the E.3 layout.
  const std::string text = format_calibration(r);
  EXPECT_NE(text.find("f = 6.1"), std::string::npos) << text;
  EXPECT_NE(text.find("vision_sensor_frame :"), std::string::npos);
  EXPECT_NE(text.find("c_x = "), std::string::npos);
}

TEST(HandEye, NoiseFreeDataIsRecoveredExactly) {
  const Truth t;
  CalibOptions o;
  o.point_abs = kPoint;
  const CalibResult r = calibrate_hand_eye(synthesise(30, 0.0, 3), o);
  EXPECT_NEAR(r.f, t.f, 1e-5);
  EXPECT_LT((r.T - t.T).norm(), 1e-3);
  EXPECT_NEAR(r.c_x, t.cx, 1e-3);
  EXPECT_LT(r.rms_px, 1e-5);
}

TEST(HandEye, DegeneratePoseSetsAreRejected) {
  CalibOptions o;
  o.point_abs = kPoint;
  EXPECT_THROW(calibrate_hand_eye(synthesise(5, 0.1, 1), o), CalibError);
  // All views from one depth and orientation: the relative points are coplanar.
  try {
    calibrate_hand_eye(synthesise(100, 0.1, 2, true), o);
    FAIL() << "coplanar pose set accepted";
  } catch (const CalibError& e) {
    EXPECT_NE(std::string(e.what()).find("degenerate"), std::string::npos) << e.what();
  }
  // One pose repeated.
  const auto one = synthesise(1, 0.0, 4);
  EXPECT_THROW(calibrate_hand_eye(std::vector<CalibSample>(50, one[0]), o), CalibError);
}

TEST(HandEye, CsvFormat) {
  const std::string text =
      "# calibration run\n# point: 500, 100, -50\nx,y,z,alpha_x,alpha_y,alpha_z,u,v\n"
      "1,2,3,0.1,0.2,0.3,100.5,200.25\n\n4,5,6,0,0,0,1,2\n";
  const CalibData d = parse_calibration_csv(text);
  ASSERT_EQ(d.samples.size(), 2u);
  EXPECT_TRUE(d.has_point);
  EXPECT_TRUE(d.point_abs.isApprox(kPoint));
  EXPECT_DOUBLE_EQ(d.samples[0].ee_pose(5), 0.3);
  EXPECT_DOUBLE_EQ(d.samples[0].v, 200.25);
  EXPECT_THROW(parse_calibration_csv("x,y,z\n1,2,3\n"), CalibError);
  try {
    parse_calibration_csv("x,y,z,alpha_x,alpha_y,alpha_z,u,v\n1,2,3,4,5,6,7,abc\n");
    FAIL();
  } catch (const CalibError& e) {
    EXPECT_NE(std::string(e.what()).find("line 2"), std::string::npos) << e.what();
  }
  EXPECT_THROW(parse_calibration_csv("x,y,z,alpha_x,alpha_y,alpha_z,u,v\n1,2,3\n"), CalibError);
}

}  // namespace
}  // namespace visforce::calib
