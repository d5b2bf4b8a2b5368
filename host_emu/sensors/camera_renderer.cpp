#include "sensors/camera_renderer.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace visforce::emu {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Largest singular value of the 2x2 matrix with columns a, b.
double sigma_max(const Vec2& a, const Vec2& b) {
  const double p = a.squaredNorm(), q = a.dot(b), r = b.squaredNorm();
  const double h = 0.5 * (p - r);
  return std::sqrt(0.5 * (p + r) + std::sqrt(h * h + q * q));
}

// A ray's hit on a plane, in the plane's 2D coordinates, with the change of that point per
// pixel step in u (ju) and v (jv).
struct PlaneHit {
  bool hit = false;
  double lambda = 0.0;
  Vec2 p, ju, jv;
};

// Plane z = h of a frame whose ray (o, d, du, dv) is already expressed in it.
PlaneHit hit_z_plane(const Vec3& o, const Vec3& d, const Vec3& du, const Vec3& dv, double h) {
  PlaneHit r;
  if (std::abs(d.z()) < 1e-15) return r;
  r.lambda = (h - o.z()) / d.z();
  if (!(r.lambda > 0.0)) return r;
  r.hit = true;
  const Vec3 P = o + r.lambda * d;
  const Vec3 Pu = r.lambda * (du - (du.z() / d.z()) * d);
  const Vec3 Pv = r.lambda * (dv - (dv.z() / d.z()) * d);
  r.p = P.head<2>();
  r.ju = Pu.head<2>();
  r.jv = Pv.head<2>();
  return r;
}

// General plane through c with unit normal n and in-plane unit axes e1, e2 (abs).
PlaneHit hit_plane(const PixelRay& ray, const Vec3& c, const Vec3& n, const Vec3& e1,
                   const Vec3& e2) {
  PlaneHit r;
  const double den = n.dot(ray.dir);
  if (std::abs(den) < 1e-15) return r;
  r.lambda = n.dot(c - ray.origin) / den;
  if (!(r.lambda > 0.0)) return r;
  r.hit = true;
  const Vec3 P = ray.origin + r.lambda * ray.dir - c;
  const Vec3 Pu = r.lambda * (ray.dir_du - (n.dot(ray.dir_du) / den) * ray.dir);
  const Vec3 Pv = r.lambda * (ray.dir_dv - (n.dot(ray.dir_dv) / den) * ray.dir);
  r.p = Vec2(P.dot(e1), P.dot(e2));
  r.ju = Vec2(Pu.dot(e1), Pu.dot(e2));
  r.jv = Vec2(Pv.dot(e1), Pv.dot(e2));
  return r;
}

// Coverage of the region {sd < 0} over the pixel and the image clearance to its boundary.
struct Region {
  double coverage;
  double clearance;
};

Region region_from(double sd, const Vec2& grad, const PlaneHit& h) {
  const double smax = sigma_max(h.ju, h.jv);
  const double clearance = smax > 0.0 ? std::abs(sd) / smax : kInf;
  if (clearance > 0.75) return Region{sd < 0.0 ? 1.0 : 0.0, clearance};
  return Region{pixel_coverage(sd, grad.dot(h.ju), grad.dot(h.jv)), clearance};
}

}  // namespace

double pixel_coverage(double a, double gx, double gy) {
  // Area of {x in [−½, ½]²: p·x + q·y < t} with p >= q >= 0 (the square's symmetry lets us take
  // absolute values and order them), t = −a.
  double p = std::abs(gx), q = std::abs(gy);
  if (q > p) std::swap(p, q);
  const double t = -a;
  if (p <= 0.0) return t > 0.0 ? 1.0 : 0.0;
  const double w1 = 0.5 * (p - q), w2 = 0.5 * (p + q);
  if (t <= -w2) return 0.0;
  if (t >= w2) return 1.0;
  if (t <= -w1) return (t + w2) * (t + w2) / (2.0 * p * q);
  if (t >= w1) return 1.0 - (w2 - t) * (w2 - t) / (2.0 * p * q);
  return 0.5 + t / p;
}

// ---- PlanarScene ---------------------------------------------------------------------------

void PlanarScene::add(const Workpiece& wp, const Pose& T_abs_wp) {
  objects_.push_back(Entry{&wp, T_abs_wp.inverse(), {}, {}});
}

void PlanarScene::set_pose(int i, const Pose& T_abs_wp) {
  objects_.at(static_cast<std::size_t>(i)).T_wp_abs = T_abs_wp.inverse();
}

PixelShade PlanarScene::shade(const PixelRay& ray) const {
  double grey = background_;
  double clearance = kInf;
  for (const Entry& e : objects_) {
    const Mat3 R = e.T_wp_abs.linear();
    const Vec3 o = e.T_wp_abs * ray.origin;
    const Vec3 d = R * ray.dir, du = R * ray.dir_du, dv = R * ray.dir_dv;
    const Contour& outline = e.wp->outline;
    const double h = e.wp->height;
    double c_top = 0.0, c_sil = 0.0;
    const PlaneHit top = hit_z_plane(o, d, du, dv, h);
    if (top.hit) {
      Vec2 g;
      const double sd = outline.signed_distance(top.p, &e.top_hint, &g);
      const Region r = region_from(sd, g, top);
      c_top = c_sil = r.coverage;
      clearance = std::min(clearance, r.clearance);
    }
    // Where the top face covers the pixel the wall behind it cannot be seen.
    if (walls_ && h > 0.0 && c_top < 1.0) {
      const PlaneHit bottom = hit_z_plane(o, d, du, dv, 0.0);
      if (bottom.hit) {
        Vec2 g;
        const double sd = outline.signed_distance(bottom.p, &e.bottom_hint, &g);
        const Region r = region_from(sd, g, bottom);
        c_sil = std::max(c_sil, r.coverage);  // the silhouette: top face or wall in front of it
        clearance = std::min(clearance, r.clearance);
      }
    }
    grey += c_top * (e.wp->grey_top - background_) + (c_sil - c_top) * (e.wp->grey_wall - background_);
  }
  return PixelShade{grey, clearance};
}

// ---- DoorScene -----------------------------------------------------------------------------

PixelShade DoorScene::shade(const PixelRay& ray) const {
  const Mat3 R = T_door_abs_.linear();
  PixelRay r{T_door_abs_ * ray.origin, R * ray.dir, R * ray.dir_du, R * ray.dir_dv};
  const double lam = door_->intersect(r.origin, r.dir);
  if (!(lam > 0.0)) return PixelShade{background_, 0.0};
  const Vec3 P = r.origin + lam * r.dir;
  const Vec2 xs = door_->unroll(P);
  const Vec3 n = door_->normal(xs);
  const double a = xs.y() / door_->radius();
  // The unrolled coordinates are an isometry of the surface: linearise on the tangent plane.
  const PlaneHit h = hit_plane(r, P, n, Vec3::UnitX(), Vec3(0.0, std::cos(a), -std::sin(a)));
  Vec2 g;
  const double sd = door_->outline().signed_distance(xs, &hint_, &g);
  PlaneHit hh = h;
  hh.p = xs;
  const Region reg = region_from(sd, g, hh);
  return PixelShade{background_ + reg.coverage * (door_->grey() - background_), reg.clearance};
}

// ---- CameraRenderer ------------------------------------------------------------------------

ImageWindow ImageWindow::centred(const CameraIntrinsics& c, int w, int h) {
  ImageWindow win;
  win.width = w;
  win.height = h;
  win.u0 = static_cast<int>(std::lround(c.cx - 0.5 * (w - 1)));
  win.v0 = static_cast<int>(std::lround(c.cy - 0.5 * (h - 1)));
  return win;
}

CameraRenderer::CameraRenderer(const CameraIntrinsics& intrinsics, const RenderSettings& settings,
                               std::uint64_t seed_value)
    : cam_(intrinsics), settings_(settings), normal_table_(4096) {
  if (settings_.block < 1 || settings_.block > 64) {
    throw std::invalid_argument("CameraRenderer: block must be in [1, 64]");
  }
  // Inverse normal CDF by Newton on erfc (done once).
  for (std::size_t i = 0; i < normal_table_.size(); ++i) {
    const double p = (static_cast<double>(i) + 0.5) / static_cast<double>(normal_table_.size());
    double x = 0.0;
    for (int it = 0; it < 100; ++it) {
      const double cdf = 0.5 * std::erfc(-x / std::sqrt(2.0));
      const double pdf = std::exp(-0.5 * x * x) / std::sqrt(2.0 * 3.141592653589793);
      const double dx = (cdf - p) / pdf;
      x -= dx;
      if (std::abs(dx) < 1e-14) break;
    }
    normal_table_[i] = static_cast<float>(x);
  }
  seed(seed_value);
}

void CameraRenderer::seed(std::uint64_t s) {
  bits_left_ = 0;
  rng_.reseed(s);
}

PixelShade CameraRenderer::shade_pixel(const RenderScene& scene, const PixelRay& ray,
                                       const ToolDisc* tool) const {
  PixelShade s = scene.shade(ray);
  if (tool != nullptr) {
    const Mat3 R = tool->T_abs_tool.linear();
    const PlaneHit h = hit_plane(ray, tool->T_abs_tool.translation(), R.col(2), R.col(0), R.col(1));
    if (h.hit) {
      const double rho = h.p.norm();
      const Vec2 g = rho > 0.0 ? Vec2(h.p / rho) : Vec2::UnitX();
      const Region reg = region_from(rho - tool->radius, g, h);
      s.grey += reg.coverage * (tool->grey - s.grey);
      s.clearance = std::min(s.clearance, reg.clearance);
    }
  }
  return s;
}

void CameraRenderer::render(const RenderScene& scene, const Pose& T_abs_cam,
                            const ImageWindow& window, std::uint8_t* out, std::ptrdiff_t stride,
                            const ToolDisc* tool) {
  render_field(scene, T_abs_cam, window, 0, 1, out, stride, tool);
}

void CameraRenderer::render_interlaced(const RenderScene& scene, const Pose& T_abs_cam_even,
                                       const Pose& T_abs_cam_odd, const ImageWindow& window,
                                       std::uint8_t* out, std::ptrdiff_t stride,
                                       const ToolDisc* tool) {
  // Window row r is full-image line v0 + r; the even lines form one field.
  const int r_even = (window.v0 % 2 == 0) ? 0 : 1;
  render_field(scene, T_abs_cam_even, window, r_even, 2, out, stride, tool);
  render_field(scene, T_abs_cam_odd, window, 1 - r_even, 2, out, stride, tool);
}

void CameraRenderer::render_field(const RenderScene& scene, const Pose& T_abs_cam,
                                  const ImageWindow& w, int first_row, int row_step,
                                  std::uint8_t* out, std::ptrdiff_t stride, const ToolDisc* tool) {
  const Mat3 R = T_abs_cam.linear();
  const double s = cam_.mu_mm / cam_.f_mm;
  const Vec3 du = s * R.col(0);   // direction change per pixel to the right
  const Vec3 dv = -s * R.col(1);  // and per pixel down
  const Vec3 base = R * Vec3(-cam_.cx * s, cam_.cy * s, -1.0);
  const Vec3 origin = T_abs_cam.translation();
  auto ray_at = [&](double u, double v) {
    return PixelRay{origin, base + u * du + v * dv, du, dv};
  };
  const double sigma = settings_.noise_sigma;
  const float* table = normal_table_.data();
  auto store = [&](std::uint8_t* px, double grey) {
    if (sigma > 0.0) {
      if (bits_left_ == 0) {
        bits_ = rng_.next();
        bits_left_ = 5;  // five 12-bit draws per 64-bit number
      }
      grey += sigma * static_cast<double>(table[bits_ & 0xFFFu]);
      bits_ >>= 12;
      --bits_left_;
    }
    grey = std::clamp(grey, 0.0, 255.0);
    *px = static_cast<std::uint8_t>(static_cast<int>(grey + 0.5));
  };
  const int B = settings_.block;
  const int rows = (w.height - first_row + row_step - 1) / row_step;  // rows of this field
  for (int kr = 0; kr < rows; kr += B) {
    const int bh = std::min(B, rows - kr);
    for (int c0 = 0; c0 < w.width; c0 += B) {
      const int bw = std::min(B, w.width - c0);
      // Block centre (full-image coordinates) and the distance to its farthest pixel corner.
      const double uc = w.u0 + c0 + 0.5 * (bw - 1);
      const double vc = w.v0 + first_row + row_step * (kr + 0.5 * (bh - 1));
      const double half_w = 0.5 * bw, half_h = 0.5 * (row_step * (bh - 1) + 1);
      const double reach = std::sqrt(half_w * half_w + half_h * half_h);
      const PixelShade centre = shade_pixel(scene, ray_at(uc, vc), tool);
      const bool uniform = centre.clearance > reach + 0.5;
      for (int i = 0; i < bh; ++i) {
        const int r = first_row + row_step * (kr + i);
        std::uint8_t* row = out + static_cast<std::ptrdiff_t>(r) * stride;
        if (uniform) {
          for (int j = 0; j < bw; ++j) store(row + c0 + j, centre.grey);
          continue;
        }
        // Near an edge: shade pixel by pixel, but skip pixels that the last shaded one proves
        // to be on the same side (its clearance bounds the distance to any edge, 1 px a step).
        const double v = w.v0 + r;
        double last_grey = 0.0, bound = -1.0;
        for (int j = 0; j < bw; ++j) {
          const int c = c0 + j;
          bound -= 1.0;
          if (!(bound > 0.75)) {
            const PixelShade px = shade_pixel(scene, ray_at(w.u0 + c, v), tool);
            last_grey = px.grey;
            bound = px.clearance;
          }
          store(row + c, last_grey);
        }
      }
    }
  }
}

}  // namespace visforce::emu
