#include "replay/io_format.hpp"

namespace visforce::hal::replay {

const char* to_string(Op op) {
  switch (op) {
    case Op::clock_now: return "clock_now";
    case Op::can_send: return "can_send";
    case Op::can_receive: return "can_receive";
    case Op::can_set_filters: return "can_set_filters";
    case Op::can_state: return "can_state";
    case Op::can_stats: return "can_stats";
    case Op::analog_write: return "analog_write";
    case Op::analog_max: return "analog_max";
    case Op::encoders_read: return "encoders_read";
    case Op::dio_write: return "dio_write";
    case Op::dio_read: return "dio_read";
    case Op::watchdog_kick: return "watchdog_kick";
    case Op::watchdog_expired: return "watchdog_expired";
    case Op::watchdog_timeout: return "watchdog_timeout";
    case Op::frame_acquire: return "frame_acquire";
    case Op::frame_release: return "frame_release";
    case Op::frame_acquire_save: return "frame_acquire_save";
    case Op::frame_finish_save: return "frame_finish_save";
    case Op::frame_stats: return "frame_stats";
  }
  return "unknown_op";
}

void put_frame(ByteWriter& w, const CanFrame& f) {
  w.u32(f.can_id);
  w.u8(f.len);
  w.u8(f.pad);
  w.u8(f.res0);
  w.u8(f.len8_dlc);
  w.bytes(f.data, kCanMaxLen);
  w.i64(f.timestamp_us);
}

CanFrame get_frame(ByteReader& r) {
  CanFrame f;
  f.can_id = r.u32();
  f.len = r.u8();
  f.pad = r.u8();
  f.res0 = r.u8();
  f.len8_dlc = r.u8();
  r.bytes(f.data, kCanMaxLen);
  f.timestamp_us = r.i64();
  return f;
}

void put_can_stats(ByteWriter& w, const CanStats& s) {
  w.u32(s.tx_frames);
  w.u32(s.rx_frames);
  w.u32(s.tx_deadline_missed);
  w.u32(s.rx_overruns);
  w.u32(s.error_frames);
  w.u32(s.bus_errors);
  w.u32(s.bus_off_events);
  w.u8(s.tx_error_counter);
  w.u8(s.rx_error_counter);
}

CanStats get_can_stats(ByteReader& r) {
  CanStats s;
  s.tx_frames = r.u32();
  s.rx_frames = r.u32();
  s.tx_deadline_missed = r.u32();
  s.rx_overruns = r.u32();
  s.error_frames = r.u32();
  s.bus_errors = r.u32();
  s.bus_off_events = r.u32();
  s.tx_error_counter = r.u8();
  s.rx_error_counter = r.u8();
  return s;
}

void put_encoder_sample(ByteWriter& w, const EncoderSample& s) {
  for (std::int32_t t : s.ticks) w.i32(t);
  w.i64(s.stamp_us);
}

EncoderSample get_encoder_sample(ByteReader& r) {
  EncoderSample s;
  for (std::int32_t& t : s.ticks) t = r.i32();
  s.stamp_us = r.i64();
  return s;
}

void put_grabber_stats(ByteWriter& w, const FrameGrabberStats& s) {
  w.u32(s.grabbed);
  w.u32(s.overwritten);
  w.u32(s.dropped);
  w.u32(s.saves_accepted);
  w.u32(s.saves_refused);
}

FrameGrabberStats get_grabber_stats(ByteReader& r) {
  FrameGrabberStats s;
  s.grabbed = r.u32();
  s.overwritten = r.u32();
  s.dropped = r.u32();
  s.saves_accepted = r.u32();
  s.saves_refused = r.u32();
  return s;
}

void put_frame_view(ByteWriter& w, const FrameView& v) {
  w.u16(v.width);
  w.u16(v.height);
  w.u32(v.stride);
  w.i64(v.exposure_us);
  w.u32(v.sequence);
  w.u8(v.buffer);
  for (std::uint32_t row = 0; row < v.height; ++row) {
    w.bytes(v.pixels + static_cast<std::size_t>(row) * v.stride, v.width);
  }
}

FrameView get_frame_view(ByteReader& r) {
  FrameView v;
  v.width = r.u16();
  v.height = r.u16();
  r.u32();  // the recorded stride: the rows are packed on the wire
  v.stride = v.width;
  v.exposure_us = r.i64();
  v.sequence = r.u32();
  v.buffer = r.u8();
  v.pixels = r.view(static_cast<std::size_t>(v.width) * v.height);
  if (v.pixels == nullptr) {
    v.width = 0;
    v.height = 0;
    v.stride = 0;
  }
  return v;
}

void put_group_header(ByteWriter& w, const GroupHeader& h) {
  w.u32(h.magic);
  w.u32(h.index);
  w.i64(h.t_us);
  w.u32(h.control_before);
  w.u32(h.bytes);
  w.u32(h.calls);
  w.u32(h.reserved);
}

GroupHeader get_group_header(ByteReader& r) {
  GroupHeader h;
  h.magic = r.u32();
  h.index = r.u32();
  h.t_us = r.i64();
  h.control_before = r.u32();
  h.bytes = r.u32();
  h.calls = r.u32();
  h.reserved = r.u32();
  return h;
}

void put_setup_header(ByteWriter& w, const SetupHeader& h) {
  w.bytes(h.magic, sizeof h.magic);
  w.u32(h.version);
  w.u32(h.header_bytes);
  w.u32(h.control_period_us);
  w.u32(h.vision_period_us);
  w.u32(h.control_steps);
  w.u32(h.vision_steps);
  w.u32(h.max_control_group);
  w.u32(h.max_vision_group);
  w.u32(h.config_prefix_bytes);
  w.u32(h.frame_origin_bytes);
  w.u32(h.device_config_bytes);
  w.u32(h.program_bytes);
  w.u32(h.skill_parameters_bytes);
  w.u32(h.config_camera_offset);
  w.u32(h.config_vision_offset);
  w.u32(h.config_control_offset);
  w.u32(h.pose_bytes);
  w.bytes(h.scenario, sizeof h.scenario);
}

SetupHeader get_setup_header(ByteReader& r) {
  SetupHeader h;
  r.bytes(h.magic, sizeof h.magic);
  h.version = r.u32();
  h.header_bytes = r.u32();
  h.control_period_us = r.u32();
  h.vision_period_us = r.u32();
  h.control_steps = r.u32();
  h.vision_steps = r.u32();
  h.max_control_group = r.u32();
  h.max_vision_group = r.u32();
  h.config_prefix_bytes = r.u32();
  h.frame_origin_bytes = r.u32();
  h.device_config_bytes = r.u32();
  h.program_bytes = r.u32();
  h.skill_parameters_bytes = r.u32();
  h.config_camera_offset = r.u32();
  h.config_vision_offset = r.u32();
  h.config_control_offset = r.u32();
  h.pose_bytes = r.u32();
  r.bytes(h.scenario, sizeof h.scenario);
  h.scenario[sizeof h.scenario - 1] = '\0';
  return h;
}

}  // namespace visforce::hal::replay
