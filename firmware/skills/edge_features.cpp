#include "skills/edge_features.hpp"

namespace visforce::skills {

// (6.10)
EdgeFeatures edge_features(const vision::ContourScan& scan, const vision::CameraIntrinsics& camera, double z_cam,
                           const EdgeFeatureConfig& cfg) {
  EdgeFeatures f;
  if (!scan.ok() || !(z_cam < 0.0)) return f;
  const double x_cam = vision::contour_offset_mm(camera, scan.tangent.x_p, z_cam);  // the edge in the camera
  // The frame relative to the edge is minus the edge relative to the frame.
  f.distance_mm = -cfg.distance_sign * (x_cam - cfg.offset_mm);
  f.angle = -cfg.angle_sign * scan.tangent.theta;
  f.valid = true;
  return f;
}

}  // namespace visforce::skills
