#pragma once
// Cameras and their mountings as the emulator's truths (docs/emulator.md, "Camera").
//
// Conventions (shared with firmware/vision): pixel (u, v), u to the right and v down, integer
// coordinates at pixel centres, the top-left pixel of the full image at (0, 0). Image-plane
// coordinates x_p = u − C_x, y_p = C_y − v. The camera frame has x to the right of the image,
// y up in the image and z pointing INTO the camera (out of the back of the lens), so the scene
// lies at z < 0, and the pinhole model of eq. 3.22 reads x = −z·x_p·μ_p/f, y = −z·y_p·μ_p/f.

#include "core/frames.hpp"

namespace visforce::emu {

struct CameraIntrinsics {
  double f_mm = 6.15;       ///< focal length (mm)
  double mu_mm = 0.011;     ///< pixel size (mm/px, square pixels)
  double cx = 255.5;        ///< principal point C_x (px, full image)
  double cy = 255.5;        ///< principal point C_y (px, full image)
  int width = 512;          ///< full (grabbed) image (px)
  int height = 512;
  double frame_rate_hz = 25.0;     ///< images per second delivered to the vision partition
  double field_interval_s = 0.02;  ///< time between the two interlaced fields' exposures
};

/// Sony XC77 (CCIR) with the 6.15 mm lens, grabbed at 512 × 512 (§5.3.1, §6.5.1): μ_p =
/// 0.011 mm, 25 Hz, fields 20 ms apart; principal point at the grabbed image's centre.
CameraIntrinsics sony_xc77();
/// Sony XC55bb (NTSC, §8.3): 7.4 µm square pixels, 640 × 480, 30 images/s, fields 1/60 s apart.
/// The book does not give its lens; the 6.15 mm lens of the XC77 is assumed.
CameraIntrinsics sony_xc55bb();

/// A camera on the robot: intrinsics and the pose of the camera frame in the end effector.
struct HandEye {
  CameraIntrinsics intrinsics;
  Pose T_ee_cam = Pose::Identity();
};

/// The book's camera frame from Tsai's external parameters (3.26)-(3.27): Tsai's H_cam maps
/// end-effector coordinates to Tsai camera coordinates (z out of the camera, y down), so
/// T_ee_cam = H_cam⁻¹ · R_x(π). R (as printed, rounded) is first projected onto the nearest
/// rotation.
Pose ee_camera_from_tsai(const Mat3& R_tsai, const Vec3& T_tsai);

/// Appendix E.3, the 'ahead' mounting used in chapter 7: f = 6.146 mm, (C_x, C_y) = (255.9,
/// 256.0), R and T as printed.
HandEye ahead_mounting_e3();
/// Appendix E.4, the 'lateral' mounting of §8.4: f = 6.192 mm, (C_x, C_y) = (255.4, 256.9).
HandEye lateral_mounting_e4();

/// A camera looking straight down on the work from `height` mm above the tool centre,
/// displaced `offset` mm from the tool centre along the tool frame's direction at `azimuth`
/// rad about tool z (the optical axis meets the work r_AB = offset from the tool centre, §6.4.1).
/// Returned as T_tool_cam for a tool frame whose z axis points up, away from the work (the
/// camera axes are then parallel to the tool's). §6.5.1: about 200 mm up (≈ 3 px/mm with the
/// XC77), offset 55 mm; §7.4: about 100 mm (≈ 5.6 px/mm).
Pose camera_over_tool(double height, double offset, double azimuth = 0.0);

/// Pinhole projection of a point in the camera frame to pixel coordinates. (3.22)
/// False when the point is not in front of the camera (z >= 0).
bool project(const CameraIntrinsics& c, const Vec3& p_cam, Vec2& uv);
/// Direction (camera frame, z = −1) of the ray through pixel (u, v). (3.22)
Vec3 ray_direction(const CameraIntrinsics& c, double u, double v);
/// Image scale (px per mm) of a plane parallel to the image at distance `depth` mm.
inline double pixels_per_mm(const CameraIntrinsics& c, double depth) {
  return c.f_mm / (c.mu_mm * depth);
}

}  // namespace visforce::emu
