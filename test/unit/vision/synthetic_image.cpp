#include "synthetic_image.hpp"

#include <algorithm>
#include <random>

namespace visforce::vision::test {

TestImage render(int width, int height, const Sdf& inside, const RenderOptions& o) {
  TestImage img;
  img.width = width;
  img.height = height;
  img.pixels.assign(static_cast<std::size_t>(width) * height, 0);
  img.coverage.assign(static_cast<std::size_t>(width) * height, 0.0);
  const int S = o.supersample;
  for (int v = 0; v < height; ++v) {
    for (int u = 0; u < width; ++u) {
      const double d = inside(u, v);
      double cov;
      if (d > 0.75) {
        cov = 0.0;
      } else if (d < -0.75) {
        cov = 1.0;
      } else {
        int n = 0;
        for (int j = 0; j < S; ++j) {
          for (int i = 0; i < S; ++i) {
            const double x = u - 0.5 + (i + 0.5) / S, y = v - 0.5 + (j + 0.5) / S;
            n += inside(x, y) < 0.0 ? 1 : 0;
          }
        }
        cov = static_cast<double>(n) / (S * S);
      }
      img.coverage[static_cast<std::size_t>(v) * width + u] = cov;
    }
  }
  if (o.blur_sigma > 0.0) {
    const int r = static_cast<int>(std::ceil(3.0 * o.blur_sigma));
    std::vector<double> k(2 * r + 1);
    double sum = 0;
    for (int i = -r; i <= r; ++i) sum += k[i + r] = std::exp(-0.5 * i * i / (o.blur_sigma * o.blur_sigma));
    for (auto& x : k) x /= sum;
    std::vector<double> tmp(img.coverage.size());
    auto at = [&](const std::vector<double>& a, int u, int v) {
      u = std::clamp(u, 0, width - 1);
      v = std::clamp(v, 0, height - 1);
      return a[static_cast<std::size_t>(v) * width + u];
    };
    for (int v = 0; v < height; ++v)
      for (int u = 0; u < width; ++u) {
        double s = 0;
        for (int i = -r; i <= r; ++i) s += k[i + r] * at(img.coverage, u + i, v);
        tmp[static_cast<std::size_t>(v) * width + u] = s;
      }
    for (int v = 0; v < height; ++v)
      for (int u = 0; u < width; ++u) {
        double s = 0;
        for (int i = -r; i <= r; ++i) s += k[i + r] * at(tmp, u, v + i);
        img.coverage[static_cast<std::size_t>(v) * width + u] = s;
      }
  }
  std::mt19937 gen(o.seed);
  std::normal_distribution<double> noise(0.0, o.noise_sigma > 0.0 ? o.noise_sigma : 1.0);
  for (std::size_t i = 0; i < img.pixels.size(); ++i) {
    double g = o.bright - img.coverage[i] * (o.bright - o.dark);
    if (o.noise_sigma > 0.0) g += noise(gen);
    img.pixels[i] = static_cast<std::uint8_t>(std::clamp(std::lround(g), 0L, 255L));
  }
  return img;
}

Sdf half_plane(double u0, double v0, double heading) {
  // Direction in pixel axes: (cos h, -sin h). Left of it (image-plane sense) is the normal
  // (-sin h, cos h) in x/y, i.e. (-sin h, -cos h) in (u, v).
  const double nu = -std::sin(heading), nv = -std::cos(heading);
  return [=](double u, double v) { return -((u - u0) * nu + (v - v0) * nv); };
}

Sdf disc(double uc, double vc, double r) {
  return [=](double u, double v) { return std::hypot(u - uc, v - vc) - r; };
}

Sdf outside_disc(double uc, double vc, double r) {
  return [=](double u, double v) { return r - std::hypot(u - uc, v - vc); };
}

Sdf ellipse(double uc, double vc, double a, double b, double angle) {
  const double c = std::cos(angle), s = std::sin(angle);
  return [=](double u, double v) {
    const double x = u - uc, y = -(v - vc);
    const double xe = c * x + s * y, ye = -s * x + c * y;
    // Scaled radial distance: exact on the boundary, adequate as a pixel classifier.
    const double k = std::hypot(xe / a, ye / b);
    return (k - 1.0) * std::min(a, b);
  };
}

Sdf convex_polygon(std::vector<std::pair<double, double>> vertices) {
  return [vertices](double u, double v) {
    double d = -1e300;
    const std::size_t n = vertices.size();
    for (std::size_t i = 0; i < n; ++i) {
      const auto [u0, v0] = vertices[i];
      const auto [u1, v1] = vertices[(i + 1) % n];
      // Edge direction in image-plane axes.
      const double heading = std::atan2(-(v1 - v0), u1 - u0);
      d = std::max(d, half_plane(u0, v0, heading)(u, v));
    }
    return d;
  };
}

Sdf intersection(Sdf a, Sdf b) {
  return [a, b](double u, double v) { return std::max(a(u, v), b(u, v)); };
}

Sdf union_of(Sdf a, Sdf b) {
  return [a, b](double u, double v) { return std::min(a(u, v), b(u, v)); };
}

}  // namespace visforce::vision::test
