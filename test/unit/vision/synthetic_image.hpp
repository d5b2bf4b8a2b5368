#pragma once
// Host-only renderer of test images with known geometry: each pixel's grey level is the exact
// area fraction (supersampled 16×16 near the boundary) of the dark object inside the pixel,
// mixed between a dark object and a bright background, optionally blurred and with seeded
// Gaussian noise, rounded to 8 bits. Shapes are signed-distance functions in pixel coordinates
// (pixel (u, v) covers [u - 1/2, u + 1/2] × [v - 1/2, v + 1/2]; v down), negative inside.
#include <cmath>
#include <cstdint>
#include <functional>
#include <vector>

#include "vision/image.hpp"

namespace visforce::vision::test {

using Sdf = std::function<double(double u, double v)>;

struct RenderOptions {
  double dark = 40.0;
  double bright = 200.0;
  double noise_sigma = 0.0;
  unsigned seed = 1;
  int supersample = 16;
  double blur_sigma = 0.0;  ///< Gaussian blur of the coverage (pixels), 0 = none
};

/// An owning host image (std::vector) with a view.
struct TestImage {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> pixels;
  std::vector<double> coverage;  ///< exact dark-area fraction per pixel (before noise/rounding)
  ImageView view() const { return ImageView(pixels.data(), width, height); }
  MutableImageView mutable_view() { return MutableImageView(pixels.data(), width, height); }
};

TestImage render(int width, int height, const Sdf& inside, const RenderOptions& options = {});

/// Half-plane left of the directed line through (u0, v0) with direction angle `heading`
/// measured in the image-plane sense (x right, y up, counter-clockwise from +x).
Sdf half_plane(double u0, double v0, double heading);
/// Disc of radius r centred at (uc, vc).
Sdf disc(double uc, double vc, double r);
/// Outside of a disc (the dark object surrounds it).
Sdf outside_disc(double uc, double vc, double r);
/// Ellipse with semi-axes a (along its own x) and b, rotated by `angle` (image-plane sense).
Sdf ellipse(double uc, double vc, double a, double b, double angle);
/// Convex polygon with vertices in pixel coordinates, counter-clockwise in the image plane.
Sdf convex_polygon(std::vector<std::pair<double, double>> vertices);
Sdf intersection(Sdf a, Sdf b);
Sdf union_of(Sdf a, Sdf b);

}  // namespace visforce::vision::test
