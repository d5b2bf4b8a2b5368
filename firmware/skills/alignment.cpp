#include "skills/alignment.hpp"

#include <cmath>

namespace visforce::skills {

const char* to_string(AlignmentStep s) {
  switch (s) {
    case AlignmentStep::centre: return "centre";
    case AlignmentStep::rotate: return "rotate";
    case AlignmentStep::tilt: return "tilt";
    case AlignmentStep::distance: return "distance";
    case AlignmentStep::done: return "done";
  }
  return "unknown";
}

void Alignment::reset() {
  step_ = AlignmentStep::centre;
  held_ = 0;
  for (MovingAverage* a : {&avg_alpha_, &avg_beta_, &avg_w_, &avg_h_, &avg_phi_}) a->reset();
  dir_x_ = dir_y_ = 1.0;
  last_h_ = last_w_ = -1.0;
}

double MovingAverage::push(double value, int window) {
  int n = window < 1 ? 1 : (window > kMaxAverageSamples ? kMaxAverageSamples : window);
  if (count > n) count = n;
  ring[next % n] = value;
  next = (next + 1) % n;
  if (count < n) ++count;
  double sum = 0.0;
  for (int k = 0; k < count; ++k) sum += ring[k];
  return sum / count;
}

AlignmentOutput Alignment::step(const vision::ImageView& image) {
  const auto areas = vision::signed_areas(image);
  const auto ext = vision::object_extent(image);
  if (!areas.ok() || !ext.ok()) return step(vision::SignedAreas{}, 0.0, 0.0, false, 0.0, 0.0);
  if (config.object == AlignmentObject::rectangle) {
    vision::RectangleConfig rc;
    rc.principal = {config.camera.c_x, config.camera.c_y};
    rc.window = config.edge_window;
    rc.edge_method = config.isef_edges ? vision::EdgeMethod::isef_lines : vision::EdgeMethod::relative_area;
    const auto f = vision::rectangle_features(image, rc);
    if (f.ok()) return step(f->areas, f->w_p, f->h_p, true, f->delta_alpha, f->delta_beta);
  }
  // No edge features (a circle or ellipse, or a rectangle not yet centred): the extents.
  return step(areas.value(), ext->width, ext->height, false, 0.0, 0.0);
}

// (5.1)-(5.4)
AlignmentOutput Alignment::step(const vision::SignedAreas& a, double w_p, double h_p, bool tilt_valid,
                                double delta_alpha, double delta_beta) {
  const AlignmentConfig& c = config;
  AlignmentOutput out;
  out.step = step_;
  if (a.object_pixels <= 0 || !(w_p > 0.0) || !(h_p > 0.0)) return out;  // stand still
  AlignmentMeasurement& m = out.m;
  m.valid = true;
  const double N = a.object_pixels;
  m.e_x_px = a.xs_ra / N * 0.5 * w_p;  // (A.29)
  m.e_y_px = a.ys_ra / N * 0.5 * h_p;  // (A.30)
  const double spread = w_p * w_p - h_p * h_p;
  const double phi = std::abs(spread) > 1.0 ? 2.0 * a.xys_ra / spread : 0.0;  // (A.31)
  const bool avg = c.object == AlignmentObject::rectangle;
  const int n = c.average_samples;
  m.w_p = avg ? avg_w_.push(w_p, n) : w_p;
  m.h_p = avg ? avg_h_.push(h_p, n) : h_p;
  m.phi = avg ? avg_phi_.push(phi, n) : phi;
  w_p = m.w_p;
  h_p = m.h_p;
  m.z_m = vision::depth_from_width(c.camera, c.x_w, w_p);          // (5.4)
  const bool rect = c.object == AlignmentObject::rectangle;
  if (rect && tilt_valid) {
    m.delta_alpha = avg_alpha_.push(delta_alpha, n);
    m.delta_beta = avg_beta_.push(delta_beta, n);
  } else if (rect) {
    avg_alpha_.reset();  // the average restarts when the edges come back
    avg_beta_.reset();
  }
  const double mm_per_px = c.camera.mu_p * -m.z_m / c.camera.f;  // (3.22) at the measured depth
  const int s = static_cast<int>(step_);
  // Step 1 (always): centre.
  out.V_cam(0) = c.K_xy * m.e_x_px * mm_per_px;
  out.V_cam(1) = c.K_xy * m.e_y_px * mm_per_px;
  out.conditions[0] = std::abs(m.e_x_px) < c.centre_px && std::abs(m.e_y_px) < c.centre_px;
  // Step 2: rotate about z (not for a circle).
  if (c.object == AlignmentObject::circle) {
    out.conditions[1] = true;
  } else {
    if (s >= 2) out.V_cam(5) = c.rz_sign * c.K_rz * m.phi;
    out.conditions[1] = std::abs(m.phi) < c.angle_rad;
  }
  // Step 3: tilt.
  if (rect) {
    const double y_w = c.x_w * h_p / w_p;
    m.tilt_x = m.delta_alpha * -m.z_m / c.x_w;
    m.tilt_y = m.delta_beta * -m.z_m / y_w;
    if (s >= 3 && tilt_valid) {
      out.V_cam(3) = c.tilt_sign_x * (c.K_tilt * -m.z_m / c.x_w) * m.delta_alpha;  // (5.1)
      out.V_cam(4) = c.tilt_sign_y * (c.K_tilt * -m.z_m / y_w) * m.delta_beta;     // (5.2)
    }
    out.conditions[2] = tilt_valid && std::abs(m.tilt_x) < c.tilt_rad && std::abs(m.tilt_y) < c.tilt_rad;
  } else {
    const int delta_h = static_cast<int>(std::lround(w_p - h_p));
    out.conditions[2] = std::abs(delta_h) <= c.delta_h_px;
    if (s >= 3 && !out.conditions[2]) {
      // Hill climbing on the perceived height (x tilt) and, for an ellipse, width (y tilt).
      if (last_h_ >= 0.0 && h_p < last_h_) dir_x_ = -dir_x_;
      out.V_cam(3) = dir_x_ * c.omega_search;
      if (c.object == AlignmentObject::ellipse) {
        if (last_w_ >= 0.0 && w_p < last_w_) dir_y_ = -dir_y_;
        out.V_cam(4) = dir_y_ * c.omega_search;
      }
    }
    last_h_ = h_p;
    last_w_ = w_p;
  }
  // Step 4 as in the experiment of §5.3.5: the rotations are switched off and the camera only
  // translates along z (and stays centred).
  if (s >= 4 && c.freeze_rotations_in_step4) out.V_cam.tail<3>().setZero();
  // Orbit feedforward about the object's centre (Fig. 5.2): v = −ω × (0, 0, z^m).
  out.V_ff(0) = -out.V_cam(4) * m.z_m;
  out.V_ff(1) = out.V_cam(3) * m.z_m;
  out.V_cam(0) += out.V_ff(0);
  out.V_cam(1) += out.V_ff(1);
  // Step 4: distance.
  if (s >= 4) out.V_cam(2) = -c.K_z * (c.z_d - m.z_m);  // (5.3)
  out.conditions[3] = std::abs(c.z_d - m.z_m) < c.depth_mm;
  // Transitions: the next step starts when all previous end conditions hold.
  bool all_previous = true;
  for (int i = 0; i < s - 1 && i < 4; ++i) all_previous = all_previous && out.conditions[i];
  const bool current_ok = s <= 4 && out.conditions[s - 1];
  if (step_ != AlignmentStep::done && all_previous && current_ok) {
    if (++held_ >= (s == 4 ? c.hold_samples : 1)) {
      step_ = static_cast<AlignmentStep>(s + 1);
      held_ = 0;
    }
  } else {
    held_ = 0;
  }
  if (step_ == AlignmentStep::done) {
    bool all = true;
    for (bool b : out.conditions) all = all && b;
    out.done = all;
  }
  out.step = step_;
  return out;
}

}  // namespace visforce::skills
