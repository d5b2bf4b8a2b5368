#pragma once
// Host-only camera images of a planar scene for the skill tests: each pixel's ray through the
// pin-hole camera (vision::CameraIntrinsics, camera z into the camera) meets the plane z = 0
// of abs; the scene is a signed-distance function there (mm, negative inside the dark object),
// scaled to pixels by the local magnification. Independent of the skills under test: it only
// uses the camera model's definition (3.22) and the vision test renderer.
#include <functional>

#include "core/frames.hpp"
#include "synthetic_image.hpp"
#include "vision/camera_model.hpp"

namespace visforce::skills::test {

using WorldSdf = std::function<double(double x, double y)>;

vision::test::TestImage render_scene(const Pose& T_abs_cam, const vision::CameraIntrinsics& cam, int width,
                                     int height, const WorldSdf& sdf, double plane_z = 0.0,
                                     const vision::test::RenderOptions& options = {});

/// A convex polygon (counter-clockwise vertices, mm) as a world SDF (exact inside, a lower bound
/// of the distance outside near vertices).
WorldSdf world_polygon(std::vector<std::pair<double, double>> vertices);

}  // namespace visforce::skills::test
