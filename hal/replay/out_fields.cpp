#include "replay/out_fields.hpp"

#include <cstring>

#include "partitions/control_partition.hpp"
#include "partitions/vision_partition.hpp"
#include "skills/corner_payload.hpp"

namespace visforce::hal::replay {

const char* to_string(OutField f) {
  switch (f) {
#define VISFORCE_X(name) \
  case OutField::name: return #name;
    VISFORCE_REPLAY_OUT_FIELDS(VISFORCE_X)
#undef VISFORCE_X
    case OutField::count: break;
  }
  return "unknown_field";
}

void OutputRecord::begin(std::uint32_t index, std::int64_t t_us) {
  w_ = ByteWriter(buf_, cap_);
  count_ = 0;
  w_.u32(kRecordMagic);
  w_.u32(index);
  w_.i64(t_us);
  w_.u32(0);
}

void OutputRecord::put_i(OutField f, std::int64_t v) {
  w_.u16(static_cast<std::uint16_t>(f));
  w_.u8(0);
  w_.u8(0);
  w_.i64(v);
  ++count_;
}

void OutputRecord::put_f(OutField f, double v) {
  w_.u16(static_cast<std::uint16_t>(f));
  w_.u8(1);
  w_.u8(0);
  w_.f64(v);
  ++count_;
}

void OutputRecord::finish() { w_.patch_u32(16, count_); }

std::size_t write_output_header(std::uint8_t* buffer, std::size_t capacity) {
  ByteWriter w(buffer, capacity);
  w.bytes(kOutputMagic, sizeof kOutputMagic);
  w.u32(kFormatVersion);
  w.u32(static_cast<std::uint32_t>(OutField::count));
  for (std::uint16_t i = 0; i < static_cast<std::uint16_t>(OutField::count); ++i) {
    const char* name = to_string(static_cast<OutField>(i));
    w.bytes(name, std::strlen(name) + 1);
  }
  return w.overflow() ? 0 : w.size();
}

namespace {

std::int64_t pack8(const std::uint8_t* p, std::size_t n) {
  std::uint64_t v = 0;
  for (std::size_t i = 0; i < n && i < 8; ++i) v |= static_cast<std::uint64_t>(p[i]) << (8 * i);
  return static_cast<std::int64_t>(v);
}

template <class V>
void put_vec(OutputRecord& out, OutField f, const V& v) {
  for (int i = 0; i < v.size(); ++i) out.put_f(f, v(i));
}

}  // namespace

void put_can_send(OutputRecord& out, const CanFrame& f, TimeUs deadline_us, HalStatus status) {
  out.put_i(OutField::can_send_id, f.can_id);
  out.put_i(OutField::can_send_len, f.len);
  out.put_i(OutField::can_send_data, pack8(f.data, f.len));
  out.put_i(OutField::can_send_deadline, deadline_us);
  out.put_i(OutField::can_send_status, static_cast<std::int64_t>(status));
}

void put_can_filters(OutputRecord& out, const CanFilter* filters, std::size_t count) {
  for (std::size_t i = 0; i < count; ++i) {
    out.put_i(OutField::can_filter_id, filters[i].id);
    out.put_i(OutField::can_filter_mask, filters[i].mask);
  }
}

void put_control_state(OutputRecord& out, const partitions::ControlPartition& control) {
  const partitions::ControlRecord& r = control.last_record();
  out.put_i(OutField::c_steps, control.steps());
  out.put_i(OutField::c_phase, static_cast<std::int64_t>(r.phase));
  out.put_i(OutField::c_reason, static_cast<std::int64_t>(r.reason));
  out.put_i(OutField::c_subtask, r.subtask);
  out.put_i(OutField::c_skill, static_cast<std::int64_t>(r.skill));
  put_vec(out, OutField::c_q, r.q);
  put_vec(out, OutField::c_abs_tf, r.abs_tf);
  put_vec(out, OutField::c_abs_ee, r.abs_ee);
  out.put_f(OutField::c_tf_rel_angle, r.tf_rel_angle);
  put_vec(out, OutField::c_W_tf_raw, r.W_tf_raw);
  put_vec(out, OutField::c_W_tf, r.W_tf);
  put_vec(out, OutField::c_V_tf_cmd, r.V_tf_cmd);
  put_vec(out, OutField::c_feedforward, r.feedforward);
  out.put_i(OutField::c_feedforward_mask, r.feedforward_mask);
  for (std::uint8_t t : r.dir_type) out.put_i(OutField::c_dir_type, t);
  for (std::uint8_t t : r.dir_form) out.put_i(OutField::c_dir_form, t);
  out.put_i(OutField::c_flags, r.flags);
  out.put_f(OutField::c_ee_omega_z, r.ee_omega_z);
  out.put_f(OutField::c_path_length, r.path_length_mm);
  out.put_f(OutField::c_relative_distance, r.relative_distance_mm);
  out.put_i(OutField::c_vision_generation, r.vision_generation);
  out.put_i(OutField::c_vision_age, r.vision_age_us);
  out.put_i(OutField::c_vision_read, r.vision_read);
  out.put_i(OutField::c_drive_state, r.drive_state);
  out.put_i(OutField::c_force_status, r.force_status);
  out.put_i(OutField::c_solve_status, r.solve_status);
  out.put_f(OutField::c_joint_scale, r.joint_scale);
  for (std::uint8_t i = 0; i < r.event_count && i < partitions::kMaxSkillEvents; ++i) {
    out.put_i(OutField::c_event_code, r.event_code[i]);
    out.put_f(OutField::c_event_value, r.event_value[i]);
  }
}

void put_vision_state(OutputRecord& out, const partitions::VisionPartition& vision) {
  const partitions::VisionResult& r = vision.last_result();
  out.put_i(OutField::v_steps, vision.steps());
  out.put_i(OutField::v_published, vision.published());
  out.put_i(OutField::v_idle, vision.idle_steps());
  out.put_i(OutField::v_sequence, r.sequence);
  out.put_i(OutField::v_frame_sequence, r.frame_sequence);
  out.put_i(OutField::v_exposure, r.exposure_us);
  out.put_i(OutField::v_completed, r.completed_us);
  out.put_i(OutField::v_subtask, r.subtask);
  out.put_i(OutField::v_skill, static_cast<std::int64_t>(r.skill));
  out.put_i(OutField::v_mode, static_cast<std::int64_t>(r.mode));
  out.put_i(OutField::v_status, static_cast<std::int64_t>(r.status));
  for (int i = 0; i < tff::kAxisCount; ++i) {
    out.put_f(OutField::v_feature, r.feature[i]);
    out.put_i(OutField::v_feature_valid, r.feature_valid[i] ? 1 : 0);
    out.put_f(OutField::v_feedforward, r.feedforward[i]);
    out.put_i(OutField::v_feedforward_valid, r.feedforward_valid[i] ? 1 : 0);
  }
  const partitions::ContourMeasurement& c = r.contour;
  out.put_i(OutField::v_contour_valid, c.valid ? 1 : 0);
  out.put_i(OutField::v_contour_scan, c.scan);
  out.put_i(OutField::v_contour_found, c.n_found);
  out.put_f(OutField::v_contour_x_p, c.x_p);
  out.put_f(OutField::v_contour_theta, c.theta);
  out.put_f(OutField::v_contour_x_cam, c.x_cam);
  out.put_f(OutField::v_contour_z_cam, c.z_cam);
  const partitions::PathEntry& p = r.path;
  out.put_i(OutField::v_path_valid, p.valid ? 1 : 0);
  out.put_i(OutField::v_path_index, p.index);
  out.put_f(OutField::v_path_x, p.x);
  out.put_f(OutField::v_path_y, p.y);
  out.put_f(OutField::v_path_theta, p.theta);
  out.put_f(OutField::v_path_s, p.s);
  out.put_i(OutField::v_curvature_valid, r.curvature_valid ? 1 : 0);
  out.put_f(OutField::v_curvature, r.curvature);
  out.put_i(OutField::v_matched_index, r.matched_index);
  out.put_i(OutField::v_corner_state, r.corner_state);
  out.put_f(OutField::v_corner, r.corner.x());
  out.put_f(OutField::v_corner, r.corner.y());
  out.put_i(OutField::v_scan_lines, r.scan_lines);
  out.put_i(OutField::v_pixels, r.pixels);
  if ((r.skill == partitions::SkillId::contour_following || r.skill == partitions::SkillId::corner_following) &&
      r.payload_size == sizeof(skills::CornerPayload)) {
    // A layout the replay knows: doubles as doubles (the board's libm may differ in the last bit,
    // within the comparer's tolerance), counters and flags as integers, padding not at all.
    skills::CornerPayload cp{};
    std::memcpy(&cp, r.payload, sizeof cp);
    out.put_i(OutField::v_payload, cp.corner_id);
    out.put_i(OutField::v_payload, cp.refine_id);
    for (double v : {cp.turn, cp.theta_before, cp.vertex_x, cp.vertex_y, cp.offset_x, cp.offset_y, cp.start_x, cp.start_y}) {
      out.put_f(OutField::v_payload, v);
    }
    out.put_i(OutField::v_payload, cp.look_ahead_edge ? 1 : 0);
    out.put_f(OutField::v_payload, cp.kappa_ahead);
    out.put_i(OutField::v_payload, cp.feedforward ? 1 : 0);
    for (float v : {cp.preview_x, cp.preview_y, cp.preview_station_mm, cp.preview_r_AB_mm}) {
      out.put_f(OutField::v_payload, static_cast<double>(v));
    }
    out.put_i(OutField::v_payload, cp.preview_kappa);
    out.put_i(OutField::v_payload, cp.preview_turn);
    for (int i = 0; i < cp.preview_kappa && i < path::kPreviewStations; ++i) out.put_f(OutField::v_payload, static_cast<double>(cp.kappa[i]));
    for (int i = 0; i < cp.preview_turn && i < path::kPreviewStations; ++i) out.put_f(OutField::v_payload, static_cast<double>(cp.ee_turn[i]));
    return;
  }
  const std::size_t n = r.payload_size < partitions::kSkillPayloadBytes ? r.payload_size : partitions::kSkillPayloadBytes;
  for (std::size_t i = 0; i < n; i += 8) out.put_i(OutField::v_payload, pack8(r.payload + i, n - i));
}

}  // namespace visforce::hal::replay
