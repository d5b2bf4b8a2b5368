#include "sensors/camera_renderer.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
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
  objects_.push_back(Entry{&wp, T_abs_wp.inverse(), {}, {},
                           std::make_shared<const OutlineTessellation>(wp.outline)});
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
    : cam_(intrinsics), settings_(settings), noise_(settings.noise_sigma, seed_value) {
  if (settings_.block < 1 || settings_.block > 64) {
    throw std::invalid_argument("CameraRenderer: block must be in [1, 64]");
  }
  // Fast-path scratch for windows up to the full image (nothing is allocated per frame).
  const int fw = std::max(cam_.width, 0), fh = std::max(cam_.height, 0);
  pixel_capacity_ = static_cast<std::size_t>(fw) * static_cast<std::size_t>(fh);
  cls_.resize(pixel_capacity_);
  mixed_.resize(pixel_capacity_);
  spans_.reserve(static_cast<std::size_t>(fh) * 32u);
  sorted_.resize(static_cast<std::size_t>(fh) * 32u);
  row_begin_.resize(static_cast<std::size_t>(fh) + 2u);
  visible_.reserve(16384);
  proj_a_.resize(16384);
  proj_b_.resize(16384);
  marked_.resize(static_cast<std::size_t>(fw));
  row_ref_.resize(static_cast<std::size_t>(fh));
  row_out_.resize(static_cast<std::size_t>(fh));
}

void CameraRenderer::seed(std::uint64_t s) { noise_.seed(s); }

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
  const PlanarScene* planar = scene.planar();
  if (!settings_.reference && tool == nullptr && planar != nullptr &&
      render_field_fast(*planar, T_abs_cam, w, first_row, row_step, out, stride)) {
    ++fast_fields_;
    return;
  }
  ++reference_fields_;
  render_field_reference(scene, T_abs_cam, w, first_row, row_step, out, stride, tool);
}

void CameraRenderer::render_field_reference(const RenderScene& scene, const Pose& T_abs_cam,
                                            const ImageWindow& w, int first_row, int row_step,
                                            std::uint8_t* out, std::ptrdiff_t stride,
                                            const ToolDisc* tool) {
  const Mat3 R = T_abs_cam.linear();
  const double s = cam_.mu_mm / cam_.f_mm;
  const Vec3 du = s * R.col(0);   // direction change per pixel to the right
  const Vec3 dv = -s * R.col(1);  // and per pixel down
  const Vec3 base = R * Vec3(-cam_.cx * s, cam_.cy * s, -1.0);
  const Vec3 origin = T_abs_cam.translation();
  auto ray_at = [&](double u, double v) {
    return PixelRay{origin, base + u * du + v * dv, du, dv};
  };
  auto store = [&](std::uint8_t* px, double grey) { *px = noise_.draw(grey); };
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

namespace {

// The pixels (u, v) of one image row within distance rho of the segment [a, b]: the interval
// [lo, hi] of u (a capsule is convex, so its cut by a line is one interval).
bool capsule_row(const Vec2& a, const Vec2& b, double rho, double v, double& lo, double& hi) {
  lo = kInf;
  hi = -kInf;
  for (const Vec2* c : {&a, &b}) {
    const double dy = v - c->y();
    const double r2 = rho * rho - dy * dy;
    if (r2 >= 0.0) {
      const double half = std::sqrt(r2);
      lo = std::min(lo, c->x() - half);
      hi = std::max(hi, c->x() + half);
    }
  }
  const Vec2 ab = b - a;
  const double len = ab.norm();
  if (len > 0.0) {
    const Vec2 e = ab / len;
    double x0 = -kInf, x1 = kInf;  // in x − a.x
    // mn <= coef·x + off <= mx
    auto clip = [&](double coef, double off, double mn, double mx) {
      if (std::abs(coef) < 1e-15) {
        if (off < mn || off > mx) {
          x0 = kInf;
          x1 = -kInf;
        }
        return;
      }
      double t0 = (mn - off) / coef, t1 = (mx - off) / coef;
      if (t0 > t1) std::swap(t0, t1);
      x0 = std::max(x0, t0);
      x1 = std::min(x1, t1);
    };
    const double dy = v - a.y();
    clip(e.x(), dy * e.y(), 0.0, len);     // along the segment
    clip(-e.y(), dy * e.x(), -rho, rho);  // across it
    if (x0 <= x1) {
      lo = std::min(lo, a.x() + x0);
      hi = std::max(hi, a.x() + x1);
    }
  }
  return lo <= hi;
}

// Do the segments [p, q] and [a, b] cross? (Crossing-number rule: a chord end on the line pq
// counts on the side "not above", so a path through a shared end is counted once.)
bool crosses(const Vec2& p, const Vec2& q, const Vec2& a, const Vec2& b) {
  const Vec2 d = q - p;
  const double sa = d.x() * (a.y() - p.y()) - d.y() * (a.x() - p.x());
  const double sb = d.x() * (b.y() - p.y()) - d.y() * (b.x() - p.x());
  if ((sa > 0.0) == (sb > 0.0)) return false;
  const Vec2 e = b - a;
  const double ta = e.x() * (p.y() - a.y()) - e.y() * (p.x() - a.x());
  const double tb = e.x() * (q.y() - a.y()) - e.y() * (q.x() - a.x());
  return (ta > 0.0) != (tb > 0.0);
}

}  // namespace

bool CameraRenderer::render_field_fast(const PlanarScene& scene, const Pose& T_abs_cam,
                                       const ImageWindow& w, int first_row, int row_step,
                                       std::uint8_t* out, std::ptrdiff_t stride) {
  if (scene.objects_.size() != 1) return false;
  const PlanarScene::Entry& obj = scene.objects_[0];
  const double h = obj.wp->height;
  if (scene.walls_ && h > 0.0) return false;
  const OutlineTessellation& tess = *obj.tess;
  const int W = w.width;
  const int rows = (w.height - first_row + row_step - 1) / row_step;
  if (W <= 0 || rows <= 0 || W > cam_.width || rows > cam_.height ||
      static_cast<std::size_t>(W) * static_cast<std::size_t>(rows) > pixel_capacity_) {
    return false;
  }
  // Rays in the workpiece frame: d(u, v) = d0 + u·dU + v·dV (u, v full-image pixels).
  const Mat3 R = T_abs_cam.linear();
  const double s = cam_.mu_mm / cam_.f_mm;
  const Vec3 du = s * R.col(0), dv = -s * R.col(1);
  const Vec3 base = R * Vec3(-cam_.cx * s, cam_.cy * s, -1.0);
  const Mat3 Rw = obj.T_wp_abs.linear();
  const Vec3 o = obj.T_wp_abs * T_abs_cam.translation();
  const Vec3 d0 = Rw * base, dU = Rw * du, dV = Rw * dv;
  // The ray's hit on the top plane and its derivatives per pixel (as hit_z_plane).
  auto hit = [&](double u, double v, Vec2& P, Vec2& ju, Vec2& jv) {
    const double dx = d0.x() + u * dU.x() + v * dV.x(), dy = d0.y() + u * dU.y() + v * dV.y();
    const double dz = d0.z() + u * dU.z() + v * dV.z();
    if (std::abs(dz) < 1e-15) return false;
    const double lam = (h - o.z()) / dz;
    if (!(lam > 0.0)) return false;
    P = Vec2(o.x() + lam * dx, o.y() + lam * dy);
    const double ku = dU.z() / dz, kv = dV.z() / dz;
    ju = Vec2(lam * (dU.x() - ku * dx), lam * (dU.y() - ku * dy));
    jv = Vec2(lam * (dV.x() - kv * dx), lam * (dV.y() - kv * dy));
    return true;
  };
  const double vfirst = w.v0 + first_row;
  const double vlast = vfirst + row_step * (rows - 1);
  // Every ray of the window must hit the plane in front of the camera (the ray's z component
  // is affine in u, v: checking the corners suffices); the largest and smallest stretch of the
  // image-to-plane map and the window's footprint come from 9 samples.
  double smax_all = 0.0, smin_all = kInf;
  Vec2 lo = Vec2::Constant(kInf), hi = -lo;
  for (int iu = 0; iu < 3; ++iu) {
    for (int iv = 0; iv < 3; ++iv) {
      const double u = iu == 0 ? w.u0 - 2.0 : (iu == 1 ? w.u0 + 0.5 * (W - 1) : w.u0 + W + 1.0);
      const double v = iv == 0 ? vfirst - 2.0 : (iv == 1 ? 0.5 * (vfirst + vlast) : vlast + 2.0);
      Vec2 P, ju, jv;
      if (!hit(u, v, P, ju, jv)) return false;
      const double smax = sigma_max(ju, jv);
      const double det = std::abs(ju.x() * jv.y() - ju.y() * jv.x());
      smax_all = std::max(smax_all, smax);
      smin_all = std::min(smin_all, smax > 0.0 ? det / smax : 0.0);
      lo = lo.cwiseMin(P);
      hi = hi.cwiseMax(P);
    }
  }
  if (!(smin_all > 0.0)) return false;
  // Pixels farther than D from the outline are certainly pure (D > 0.75 px at every pixel) and
  // on the side of their row neighbour (D exceeds the plane step between neighbours).
  const double D = 1.05 * smax_all;
  const Vec2 margin = Vec2::Constant(D + tess.max_sag() + 1e-6);
  visible_.clear();
  if (!tess.pieces_in_box(lo - margin, hi + margin, visible_)) return false;
  const int nvis = static_cast<int>(visible_.size());
  if (nvis > static_cast<int>(proj_a_.size())) return false;
  // Chords in the image (a chord of the plane is a segment of the image).
  const Pose T_cam_wp = T_abs_cam.inverse() * obj.T_wp_abs.inverse();
  const Mat3 Mc = T_cam_wp.linear();
  const Vec3 mc = T_cam_wp.translation() + h * Mc.col(2);
  auto project = [&](const Vec2& p, Vec2& uv) {
    const Vec3 pc = Mc.col(0) * p.x() + Mc.col(1) * p.y() + mc;
    if (!(pc.z() < -1e-9)) return false;
    uv = Vec2(cam_.cx + pc.x() / (-pc.z() * s), cam_.cy + pc.y() / (pc.z() * s));
    return true;
  };
  // Mark, row by row, the pixels within the image distance rho of each chord: rho covers plane
  // distance D + sag at the smallest stretch, so every pixel within D of the outline is marked
  // with the pieces that can hold its closest point.
  spans_.clear();
  for (int k = 0; k < nvis; ++k) {
    const int i = visible_[static_cast<std::size_t>(k)];
    const OutlineTessellation::Piece& pc = tess.piece(i);
    Vec2& A = proj_a_[static_cast<std::size_t>(k)];
    Vec2& Bp = proj_b_[static_cast<std::size_t>(k)];
    if (!project(pc.a, A) || !project(pc.a + pc.len * pc.e, Bp)) return false;
    const double rho = 1.05 * (D + pc.sag) / smin_all + 0.01;
    const double vmin = std::min(A.y(), Bp.y()) - rho, vmax = std::max(A.y(), Bp.y()) + rho;
    const int k_lo = std::max(0, static_cast<int>(std::ceil((vmin - vfirst) / row_step)));
    const int k_hi = std::min(rows - 1, static_cast<int>(std::floor((vmax - vfirst) / row_step)));
    for (int kr = k_lo; kr <= k_hi; ++kr) {
      double xl, xh;
      if (!capsule_row(A, Bp, rho, vfirst + row_step * kr, xl, xh)) continue;
      const int c_lo = std::max(0, static_cast<int>(std::ceil(xl - w.u0)));
      const int c_hi = std::min(W - 1, static_cast<int>(std::floor(xh - w.u0)));
      if (c_lo > c_hi) continue;
      if (spans_.size() == spans_.capacity()) return false;
      spans_.push_back(Span{kr, c_lo, c_hi, i});
    }
  }
  // Spans by row (counting sort), each row's by first column (insertion sort).
  std::fill(row_begin_.begin(), row_begin_.begin() + rows + 1, 0);
  for (const Span& sp : spans_) ++row_begin_[static_cast<std::size_t>(sp.row) + 1];
  for (int k = 0; k < rows; ++k) row_begin_[static_cast<std::size_t>(k) + 1] += row_begin_[static_cast<std::size_t>(k)];
  {
    // Fill positions: a second cursor per row, kept in row_ref_ col (reset below).
    for (int k = 0; k < rows; ++k) row_ref_[static_cast<std::size_t>(k)].col = row_begin_[static_cast<std::size_t>(k)];
    for (const Span& sp : spans_) sorted_[static_cast<std::size_t>(row_ref_[static_cast<std::size_t>(sp.row)].col++)] = sp;
    for (int k = 0; k < rows; ++k) {
      Span* b = &sorted_[static_cast<std::size_t>(row_begin_[static_cast<std::size_t>(k)])];
      const int n = row_begin_[static_cast<std::size_t>(k) + 1] - row_begin_[static_cast<std::size_t>(k)];
      for (int x = 1; x < n; ++x) {
        const Span t = b[x];
        int y = x - 1;
        while (y >= 0 && b[y].c_lo > t.c_lo) {
          b[y + 1] = b[y];
          --y;
        }
        b[y + 1] = t;
      }
    }
  }
  const double bg = scene.background_;
  const double g_in = bg + 1.0 * (obj.wp->grey_top - bg) + 0.0 * (obj.wp->grey_wall - bg);
  const double g_out = bg + 0.0 * (obj.wp->grey_top - bg) + 0.0 * (obj.wp->grey_wall - bg);
  // Shade the marked pixels of each row; the others take the side of a shaded neighbour.
  for (int k = 0; k < rows; ++k) {
    const double v = vfirst + row_step * k;
    std::uint8_t* crow = &cls_[static_cast<std::size_t>(k) * static_cast<std::size_t>(W)];
    double* mrow = &mixed_[static_cast<std::size_t>(k) * static_cast<std::size_t>(W)];
    const Span* b = &sorted_[static_cast<std::size_t>(row_begin_[static_cast<std::size_t>(k)])];
    const int n = row_begin_[static_cast<std::size_t>(k) + 1] - row_begin_[static_cast<std::size_t>(k)];
    int nm = 0, done = -1, first_exact = -1;
    for (int j = 0; j < n; ++j) {
      for (int c = std::max(b[j].c_lo, done + 1); c <= b[j].c_hi; ++c) {
        Marked& m = marked_[static_cast<std::size_t>(nm++)];
        m.col = c;
        m.exact = false;
        m.inside = false;
        m.cov = 0.0;
        done = c;
        Vec2 P, ju, jv;
        if (!hit(w.u0 + c, v, P, ju, jv)) return false;
        // Candidate pieces (spans holding c), nearest chord first; a piece whose chord is
        // farther than best + sag cannot hold the closest point.
        int cand[16];
        double lb[16];
        int nc = 0;
        for (int x = 0; x < n; ++x) {
          if (b[x].c_lo > c) break;
          if (b[x].c_hi < c) continue;
          if (nc == 16) return false;  // a crowded pixel: the reference path
          const double l = tess.chord_distance(b[x].piece, P) - tess.piece(b[x].piece).sag;
          int y = nc++;
          while (y > 0 && lb[y - 1] > l) {
            lb[y] = lb[y - 1];
            cand[y] = cand[y - 1];
            --y;
          }
          lb[y] = l;
          cand[y] = b[x].piece;
        }
        if (nc == 0 || lb[0] > D) continue;  // far: side from a neighbour
        OutlineTessellation::Foot best;
        best.dist2 = kInf;
        for (int x = 0; x < nc; ++x) {
          if (lb[x] > 0.0 && lb[x] * lb[x] >= best.dist2) break;
          const OutlineTessellation::Foot f = tess.foot(cand[x], P);
          if (f.dist2 < best.dist2) best = f;
        }
        if (!(best.dist2 <= D * D)) continue;
        Vec2 g;
        const double sd = tess.signed_distance(P, best, g);
        PlaneHit ph;
        ph.hit = true;
        ph.p = P;
        ph.ju = ju;
        ph.jv = jv;
        const Region reg = region_from(sd, g, ph);
        m.exact = true;
        m.inside = sd < 0.0;
        m.cov = reg.coverage;
        if (first_exact < 0) first_exact = nm - 1;
      }
    }
    RowRef& ref = row_ref_[static_cast<std::size_t>(k)];
    if (first_exact < 0) {
      ref.state = 0;
      continue;
    }
    bool side = marked_[static_cast<std::size_t>(first_exact)].inside;
    ref.state = 2;
    int col = 0;
    auto pure = [&](int from, int to, bool in) {
      if (to <= from) return;
      std::memset(crow + from, in ? 1 : 0, static_cast<std::size_t>(to - from));
      if (ref.state == 2) {
        ref.state = 1;
        ref.col = from;
        ref.inside = in;
      }
    };
    for (int x = 0; x < nm; ++x) {
      const Marked& m = marked_[static_cast<std::size_t>(x)];
      pure(col, m.col, side);
      if (m.exact) {
        side = m.inside;
        if (m.cov == 0.0 || m.cov == 1.0) {
          crow[m.col] = m.cov == 1.0 ? 1 : 0;
        } else {
          crow[m.col] = 2;
          mrow[m.col] = bg + m.cov * (obj.wp->grey_top - bg) + 0.0 * (obj.wp->grey_wall - bg);
        }
      } else {
        pure(m.col, m.col + 1, side);
      }
      col = m.col + 1;
    }
    pure(col, W, side);
  }
  // Rows with no pixel near the outline: their side by counting the chords crossed on the way
  // from a known pixel of another row (both far from the outline, so chords and outline give
  // the same parity).
  auto plane_point = [&](int k, int c) {
    Vec2 P, ju, jv;
    hit(w.u0 + c, vfirst + row_step * k, P, ju, jv);
    return P;
  };
  auto side_from = [&](int k_from, int k_to) {
    const RowRef& r = row_ref_[static_cast<std::size_t>(k_from)];
    const Vec2 p = plane_point(k_from, r.col), q = plane_point(k_to, 0);
    bool in = r.inside;
    const Vec2 slo = p.cwiseMin(q), shi = p.cwiseMax(q);
    for (int x = 0; x < nvis; ++x) {
      const OutlineTessellation::Piece& pc = tess.piece(visible_[static_cast<std::size_t>(x)]);
      if (pc.lo.x() > shi.x() || pc.hi.x() < slo.x() || pc.lo.y() > shi.y() || pc.hi.y() < slo.y()) continue;
      if (crosses(p, q, pc.a, pc.a + pc.len * pc.e)) in = !in;
    }
    return in;
  };
  int known = -1;
  for (int k = 0; k < rows; ++k) {
    if (row_ref_[static_cast<std::size_t>(k)].state == 1) {
      known = k;
      break;
    }
  }
  bool any_unknown = false;
  for (int k = 0; k < rows; ++k) any_unknown = any_unknown || row_ref_[static_cast<std::size_t>(k)].state == 0;
  if (any_unknown) {
    if (known < 0) {
      // Nothing in view near the outline: one exact query decides the first row.
      const int k0 = row_ref_[0].state == 0 ? 0 : -1;
      if (k0 < 0) return false;  // every pixel of the known rows exact: no far reference
      ClosestHint hint;
      const bool in = obj.wp->outline.signed_distance(plane_point(0, 0), &hint) < 0.0;
      row_ref_[0] = RowRef{1, 0, in};
      std::memset(&cls_[0], in ? 1 : 0, static_cast<std::size_t>(W));
      known = 0;
    }
    // Downwards from the first known row, then upwards from it: each row without a shaded
    // pixel takes its side from the nearest known row before it.
    int last = known;
    auto settle = [&](int k) {
      RowRef& r = row_ref_[static_cast<std::size_t>(k)];
      if (r.state == 1) {
        last = k;
      } else if (r.state == 0) {
        const bool in = side_from(last, k);
        std::memset(&cls_[static_cast<std::size_t>(k) * static_cast<std::size_t>(W)], in ? 1 : 0, static_cast<std::size_t>(W));
        r = RowRef{1, 0, in};
        last = k;
      }
    };
    for (int k = known + 1; k < rows; ++k) settle(k);
    last = known;
    for (int k = known - 1; k >= 0; --k) settle(k);
  }
  // Noise in the reference path's order (blocks, then rows, then columns): the same draws land
  // on the same pixels.
  const std::uint8_t* table[2] = {noise_.table_for(g_out), noise_.table_for(g_in)};
  const int B = settings_.block;
  std::uint8_t tmp[64 * 64];
  for (int k = 0; k < rows; ++k) row_out_[static_cast<std::size_t>(k)] = out + static_cast<std::ptrdiff_t>(first_row + row_step * k) * stride;
  for (int kr = 0; kr < rows; kr += B) {
    const int bh = std::min(B, rows - kr);
    for (int c0 = 0; c0 < W; c0 += B) {
      const int bw = std::min(B, W - c0);
      const std::size_t at0 = static_cast<std::size_t>(kr) * static_cast<std::size_t>(W) + static_cast<std::size_t>(c0);
      // A block of one pure grey: its draws in one run, then copied row by row.
      const std::uint8_t c = cls_[at0];
      bool uniform = c < 2;
      for (int i = 0; i < bh && uniform; ++i) {
        const std::uint8_t* cr = &cls_[at0 + static_cast<std::size_t>(i) * static_cast<std::size_t>(W)];
        if (bw == 8) {
          std::uint64_t word;
          std::memcpy(&word, cr, 8);
          uniform = word == 0x0101010101010101ull * c;
        } else {
          for (int j = 0; j < bw && uniform; ++j) uniform = cr[j] == c;
        }
      }
      if (uniform) {
        noise_.fill(tmp, bw * bh, table[c]);
        for (int i = 0; i < bh; ++i) {
          std::uint8_t* dst = row_out_[static_cast<std::size_t>(kr + i)] + c0;
          if (bw == 8) {
            std::memcpy(dst, tmp + i * 8, 8);  // one 8-byte move
          } else {
            std::memcpy(dst, tmp + i * bw, static_cast<std::size_t>(bw));
          }
        }
        continue;
      }
      for (int i = 0; i < bh; ++i) {
        const int k = kr + i;        const std::size_t at = static_cast<std::size_t>(k) * static_cast<std::size_t>(W) + static_cast<std::size_t>(c0);
        const std::uint8_t* cr = &cls_[at];
        std::uint8_t* px = out + static_cast<std::ptrdiff_t>(first_row + row_step * k) * stride + c0;
        const std::uint8_t cc = cr[0];
        bool same = cc < 2;
        for (int j = 1; j < bw && same; ++j) same = cr[j] == cc;
        if (same) {
          noise_.fill(px, bw, table[cc]);
          continue;
        }
        // Runs of one pure grey by table, mixed pixels one by one (the same draws in order).
        for (int j = 0; j < bw;) {
          const std::uint8_t cj = cr[j];
          if (cj == 2) {
            px[j] = noise_.draw(mixed_[at + static_cast<std::size_t>(j)]);
            ++j;
            continue;
          }
          int e = j + 1;
          while (e < bw && cr[e] == cj) ++e;
          noise_.fill(px + j, e - j, table[cj]);
          j = e;
        }
      }
    }
  }
  return true;
}

}  // namespace visforce::emu
