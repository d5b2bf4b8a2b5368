#pragma once
// The pin-hole camera of §3.9.1: intrinsic parameters f (mm), μ_p (mm/pixel, square pixels)
// and the principal point (C_x, C_y) in pixel coordinates. The camera frame has x to the right
// of the image, y up and z pointing into the camera (Fig. 3.33, (3.27)), so points in front of
// the lens have z < 0.

#include <cstdint>

#include "core/frames.hpp"
#include "core/status.hpp"
#include "core/types.hpp"

namespace visforce::vision {

struct CameraIntrinsics {
  double f = 6.146;    ///< focal length (mm); default: the calibration of Appendix E.3
  double mu_p = 0.011; ///< effective pixel size (mm/pixel) of the XC77
  double c_x = 255.9;  ///< principal point (pixels, u to the right)
  double c_y = 256.0;  ///< (pixels, v down)
};

/// Image-plane coordinates (pixels) relative to the principal point: x_p right, y_p up.
struct ImagePlanePoint {
  double x_p = 0.0;
  double y_p = 0.0;
};

inline ImagePlanePoint to_image_plane(const CameraIntrinsics& cam, double u, double v) {
  return {u - cam.c_x, cam.c_y - v};
}
inline double to_u(const CameraIntrinsics& cam, double x_p) { return x_p + cam.c_x; }
inline double to_v(const CameraIntrinsics& cam, double y_p) { return cam.c_y - y_p; }

/// The camera-frame point (mm) at depth z_cam (< 0) that images at (x_p, y_p). (3.22)
Vec3 back_project(const CameraIntrinsics& cam, const ImagePlanePoint& p, double z_cam);

/// Image-plane coordinates of a camera-frame point; `invalid_argument` when the point is not in
/// front of the camera (z >= 0). (3.22)
Result<ImagePlanePoint> project(const CameraIntrinsics& cam, const Vec3& P_cam);

/// ^c_cam x of (6.10): the contour's x in the camera frame (mm) from ^c x_p (pixels). (6.10)
double contour_offset_mm(const CameraIntrinsics& cam, double x_p, double z_cam);

/// Pixels per mm on an object plane at depth z_cam (< 0). (3.22)
double pixels_per_mm(const CameraIntrinsics& cam, double z_cam);

/// Depth of the object plane from the known width x_w (mm) of the object and its perceived
/// width w_p (pixels): z^m = -x_w·f/(w_p·μ_p). (5.4)
double depth_from_width(const CameraIntrinsics& cam, double x_w, double w_p);

/// ^ee_cam H from the extrinsic parameters (R, T) of a Tsai-style calibration, which map
/// end-effector coordinates to Tsai's camera frame (z out of the camera): the inverse of
/// (3.26), turned by π about x so that z points into the camera. R is replaced by the nearest
/// rotation (printed calibrations such as E.3 are rounded). (3.26), (3.27)
Pose camera_pose_from_tsai(const Mat3& R, const Vec3& T);

}  // namespace visforce::vision
