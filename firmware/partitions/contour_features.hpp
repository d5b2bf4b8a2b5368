#pragma once
// The generic vision mode `contour` (§6.4.3, SUBTASK 1.3 of §4.5.1): from one scanned contour
// tangent in the image to
//   * the features of the task-frame directions that ask for them (tff::FeatureInput sense:
//     the frame relative to the feature, so that K·(f^d − f^m) moves the frame towards the
//     set-point, Table 3.1), and
//   * one entry of the measured path: the corrected offset contour of (6.10)-(6.14).
//
// Distances. "feature distance in camera frame" on an axial direction a: the vector d from the
// camera's optical axis (its point on the object plane) to the nearest point of the contour
// line, expressed in the task frame; f^m_a = −d_a. Without "in camera frame" the vector starts
// at the task-frame origin projected along the optical axis onto the object plane. A direction
// within about 25° of the optical axis has no distance feature (invalid).
// Angles. On a polar direction k whose axis is (anti)parallel to the optical axis (within
// about 25°), f^m_k = −s·^c θ with s = ±1 the sense of that axis along the camera z axis; other
// polar directions have no angle feature.

#include "core/frames.hpp"
#include "partitions/firmware_config.hpp"
#include "partitions/messages.hpp"
#include "tff/task_spec.hpp"
#include "vision/contour_scanner.hpp"

namespace visforce::partitions {

/// Does the subtask read any vision feature (a vision term, a shared vision term, or an
/// until/abort comparison on a feature)?
bool uses_vision_features(const tff::SubtaskSpec& s);

/// Does the subtask's until or abort clause compare a vision feature?
bool end_condition_reads_features(const tff::SubtaskSpec& s);

/// Fills result.contour from a scan (valid when the scan is ok): x_p, θ, (6.10).
void measure_contour(const vision::ContourScan& scan, const FirmwareConfig& cfg, ContourMeasurement& out);

/// Features of every direction of `spec` from a valid contour measurement; R_tf_cam and
/// p_cam_tf (the task-frame origin in the camera frame) at the exposure time.
void contour_features(const tff::SubtaskSpec& spec, const ContourMeasurement& m, const Mat3& R_tf_cam,
                      const Vec3& p_cam_tf, VisionResult& result);

/// The corrected offset contour point of (6.10)-(6.14) in abs for a valid measurement, with the
/// pose at exposure: T_abs_ee, T_ee_tf and the filtered contact wrench W_tf. The camera-setup
/// correction (6.14) is applied in its vector form, p += F_abs / ^cam k, with F_abs the contact
/// force on the robot (abs axes), which is what the printed matrix encodes for its own choice of
/// the task frame's y axis. The entry's θ is the tangent angle in abs, oriented along the task
/// frame's x axis (the direction of travel). index and s are left to the caller.
PathEntry offset_contour_entry(const ContourMeasurement& m, const FirmwareConfig& cfg, const Pose& T_abs_ee,
                               const Pose& T_ee_tf, const Wrench& W_tf);

}  // namespace visforce::partitions
