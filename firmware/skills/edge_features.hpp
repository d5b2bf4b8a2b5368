#pragma once
// Vision features of an edge for the fixed-EOL tasks (TASK 5b car-door polishing, §8.4, and
// SUBTASK 1.3 of §4.5.1): the contour line found by the scanner (6.8)/(6.9) as the "feature
// distance in camera frame" of an axial direction and the "feature angle in camera frame" of
// the polar one, in the sense the hybrid controller expects (tff/hybrid_controller.hpp: the
// value is the frame's pose relative to the feature, so K·(f^d − f^m) moves the frame onto it).
//
// The camera's x axis (the scanner's x_p) is mapped onto the task axis the program controls by
// `distance_sign` (+1 when the task axis is the camera's x axis, −1 when opposite), and the
// image rotation onto the task's polar axis by `angle_sign` (+1 when the task z axis is the
// camera z axis, −1 when opposite).

#include "vision/camera_model.hpp"
#include "vision/contour_scanner.hpp"

namespace visforce::skills {

struct EdgeFeatureConfig {
  double distance_sign = 1.0;
  double angle_sign = 1.0;
  double offset_mm = 0.0;  ///< desired edge position in the camera x (the "safe distance" of TASK 5b)
};

struct EdgeFeatures {
  bool valid = false;
  double distance_mm = 0.0;  ///< the frame relative to the edge, along the task axis (mm)
  double angle = 0.0;        ///< the frame relative to the edge, about the task polar axis (rad)
};

/// From one scan at a known depth z_cam (< 0) of the edge plane in the camera. (6.10)
EdgeFeatures edge_features(const vision::ContourScan& scan, const vision::CameraIntrinsics& camera, double z_cam,
                           const EdgeFeatureConfig& cfg = {});

}  // namespace visforce::skills
