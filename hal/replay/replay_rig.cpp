#include "replay/replay_rig.hpp"

#include <cstddef>
#include <cstring>

#include "skills/registry.hpp"

namespace visforce::hal::replay {

const char* to_string(ReplayError e) {
  switch (e) {
    case ReplayError::ok: return "ok";
    case ReplayError::end_of_stream: return "end_of_stream";
    case ReplayError::read_failed: return "read_failed";
    case ReplayError::bad_magic: return "bad_magic";
    case ReplayError::bad_version: return "bad_version";
    case ReplayError::layout_mismatch: return "layout_mismatch";
    case ReplayError::group_too_large: return "group_too_large";
    case ReplayError::output_overflow: return "output_overflow";
    case ReplayError::write_failed: return "write_failed";
    case ReplayError::not_started: return "not_started";
  }
  return "unknown_replay_error";
}

bool read_exact(ReplaySource& src, void* dst, std::size_t n) {
  auto* p = static_cast<std::uint8_t*>(dst);
  while (n > 0) {
    const std::size_t got = src.read(p, n);
    if (got == 0) return false;
    p += got;
    n -= got;
  }
  return true;
}

const GroupHeader* GroupStream::peek() {
  if (have_) return &header_;
  if (error_ != ReplayError::ok) return nullptr;
  std::uint8_t raw[kGroupHeaderBytes];
  const std::size_t first = src_.read(raw, sizeof raw);
  if (first == 0) {
    error_ = ReplayError::end_of_stream;
    return nullptr;
  }
  if (first < sizeof raw && !read_exact(src_, raw + first, sizeof raw - first)) {
    error_ = ReplayError::read_failed;
    return nullptr;
  }
  ByteReader r(raw, sizeof raw);
  header_ = get_group_header(r);
  if (header_.magic != kGroupMagic) {
    error_ = ReplayError::bad_magic;
    return nullptr;
  }
  if (header_.bytes > cap_) {
    error_ = ReplayError::group_too_large;
    return nullptr;
  }
  if (!read_exact(src_, buf_, header_.bytes)) {
    error_ = ReplayError::read_failed;
    return nullptr;
  }
  have_ = true;
  return &header_;
}

SetupHeader local_setup_layout() {
  using partitions::FirmwareConfig;
  SetupHeader h;
  std::memcpy(h.magic, kSetupMagic, sizeof h.magic);
  h.version = kFormatVersion;
  h.header_bytes = kSetupHeaderBytes;
  h.config_prefix_bytes = offsetof(FirmwareConfig, program);
  h.frame_origin_bytes = sizeof(FirmwareConfig::frame_origin);
  h.device_config_bytes = sizeof(partitions::DeviceConfig);
  h.program_bytes = sizeof(tff::Program);
  h.skill_parameters_bytes = sizeof(skills::SkillParameters);
  h.config_camera_offset = offsetof(FirmwareConfig, camera);
  h.config_vision_offset = offsetof(FirmwareConfig, vision);
  h.config_control_offset = offsetof(FirmwareConfig, control);
  h.pose_bytes = sizeof(Pose);
  return h;
}

ReplayError load_setup(ReplaySource& src, ReplaySetup& out) {
  std::uint8_t raw[kSetupHeaderBytes];
  if (!read_exact(src, raw, sizeof raw)) return ReplayError::read_failed;
  ByteReader r(raw, sizeof raw);
  const SetupHeader h = get_setup_header(r);
  if (std::memcmp(h.magic, kSetupMagic, sizeof h.magic) != 0) return ReplayError::bad_magic;
  if (h.version != kFormatVersion || h.header_bytes != kSetupHeaderBytes) return ReplayError::bad_version;
  const SetupHeader mine = local_setup_layout();
  if (h.config_prefix_bytes != mine.config_prefix_bytes || h.frame_origin_bytes != mine.frame_origin_bytes ||
      h.device_config_bytes != mine.device_config_bytes || h.program_bytes != mine.program_bytes ||
      h.skill_parameters_bytes != mine.skill_parameters_bytes || h.config_camera_offset != mine.config_camera_offset ||
      h.config_vision_offset != mine.config_vision_offset || h.config_control_offset != mine.config_control_offset ||
      h.pose_bytes != mine.pose_bytes) {
    return ReplayError::layout_mismatch;
  }
  out.header = h;
  // The structures are plain data of identical layout on both sides (checked above); the
  // program pointer is not carried but set to the program read next.
  if (!read_exact(src, static_cast<void*>(&out.config), h.config_prefix_bytes) ||
      !read_exact(src, out.config.frame_origin, h.frame_origin_bytes) ||
      !read_exact(src, static_cast<void*>(&out.devices), h.device_config_bytes) ||
      !read_exact(src, static_cast<void*>(&out.program), h.program_bytes) ||
      !read_exact(src, static_cast<void*>(&skills::skill_parameters()), h.skill_parameters_bytes)) {
    return ReplayError::read_failed;
  }
  out.config.program = &out.program;
  return ReplayError::ok;
}

ReplayRig::ReplayRig(const ReplaySetup& setup, GroupStream& control_in, GroupStream& vision_in,
                     std::uint8_t* control_out, std::size_t control_out_bytes, std::uint8_t* vision_out,
                     std::size_t vision_out_bytes)
    : setup_(setup),
      control_in_(control_in),
      vision_in_(vision_in),
      control_buf_(control_out),
      control_cap_(control_out_bytes),
      vision_buf_(vision_out),
      vision_cap_(vision_out_bytes),
      control_out_(control_out, control_out_bytes),
      vision_out_(vision_out, vision_out_bytes) {}

ReplayError ReplayRig::emit(OutputRecord& out, ReplaySink& sink) {
  out.finish();
  if (out.overflow()) return ReplayError::output_overflow;
  return sink.write(out.data(), out.size()) ? ReplayError::ok : ReplayError::write_failed;
}

ReplayError ReplayRig::start(ReplaySink& control_sink, ReplaySink& vision_sink) {
  for (int side = 0; side < 2; ++side) {
    std::uint8_t* buf = side == 0 ? control_buf_ : vision_buf_;
    const std::size_t n = write_output_header(buf, side == 0 ? control_cap_ : vision_cap_);
    if (n == 0) return ReplayError::output_overflow;
    if (!(side == 0 ? control_sink : vision_sink).write(buf, n)) return ReplayError::write_failed;
  }
  // The construction groups: whatever the constructors ask their HAL.
  const GroupHeader* c = control_in_.peek();
  if (c == nullptr) return control_in_.error() == ReplayError::end_of_stream ? ReplayError::read_failed : control_in_.error();
  if (c->index != 0) return ReplayError::bad_magic;
  control_out_.begin(0, 0);
  control_hal_.cursor().begin(control_in_.payload(), c->bytes, 0, &control_out_);
  control_.emplace(control_hal_.hal(), channels_, setup_.config, setup_.devices);
  finish_step(control_hal_, control_out_, false);
  control_in_.consume();
  ReplayError e = emit(control_out_, control_sink);
  if (e != ReplayError::ok) return e;

  const GroupHeader* v = vision_in_.peek();
  if (v == nullptr) return vision_in_.error() == ReplayError::end_of_stream ? ReplayError::read_failed : vision_in_.error();
  if (v->index != 0) return ReplayError::bad_magic;
  vision_out_.begin(0, 0);
  vision_hal_.cursor().begin(vision_in_.payload(), v->bytes, 0, &vision_out_);
  vision_.emplace(vision_hal_.hal(), channels_, setup_.config);
  finish_step(vision_hal_, vision_out_, false);
  vision_in_.consume();
  return emit(vision_out_, vision_sink);
}

void ReplayRig::finish_step(ReplayHal& h, OutputRecord& out, bool late) {
  const std::uint32_t m = h.cursor().end();
  if (m != 0) mismatched_.fetch_add(1u, std::memory_order_relaxed);
  out.put_i(OutField::replay_mismatches, m);
  out.put_i(OutField::pil_late, late ? 1 : 0);
}

ReplayError ReplayRig::control_step(ReplaySink& sink) {
  if (!control_) return ReplayError::not_started;
  const GroupHeader* g = control_in_.peek();
  if (g == nullptr) return control_in_.error();
  control_out_.begin(g->index, g->t_us);
  control_hal_.cursor().begin(control_in_.payload(), g->bytes, g->t_us, &control_out_);
  const std::uint64_t c0 = control_ticks_ != nullptr ? control_ticks_() : 0u;
  control_->step(g->t_us);
  if (control_ticks_ != nullptr && g->t_us >= cost_from_us_) control_cost_.add(control_ticks_() - c0);
  put_control_state(control_out_, *control_);
  finish_step(control_hal_, control_out_, false);
  control_in_.consume();
  // The telemetry ring has no other reader here; keep it from filling.
  rt::SpscRing<partitions::ControlRecord, partitions::kControlLogCapacity>::Message m;
  while (channels_.control_log.pop(m)) {
  }
  control_done_.fetch_add(1u, std::memory_order_acq_rel);
  return emit(control_out_, sink);
}

std::int64_t ReplayRig::next_vision_due() {
  const GroupHeader* g = vision_in_.peek();
  return g == nullptr ? -1 : static_cast<std::int64_t>(g->control_before);
}

ReplayError ReplayRig::vision_step(ReplaySink& sink) {
  if (!vision_) return ReplayError::not_started;
  const GroupHeader* g = vision_in_.peek();
  if (g == nullptr) return vision_in_.error();
  const std::uint32_t before = control_done();
  vision_out_.begin(g->index, g->t_us);
  vision_hal_.cursor().begin(vision_in_.payload(), g->bytes, g->t_us, &vision_out_);
  const std::uint64_t v0 = vision_ticks_ != nullptr ? vision_ticks_() : 0u;
  vision_->step(g->t_us);
  if (vision_ticks_ != nullptr && g->t_us >= cost_from_us_) vision_cost_.add(vision_ticks_() - v0);
  put_vision_state(vision_out_, *vision_);
  const std::uint32_t after = control_done();
  const bool late = before != g->control_before || after != g->control_before;
  if (late) ++late_;
  finish_step(vision_hal_, vision_out_, late);
  vision_in_.consume();
  rt::SpscRing<partitions::VisionRecord, partitions::kVisionLogCapacity>::Message m;
  while (channels_.vision_log.pop(m)) {
  }
  ++vision_done_;
  return emit(vision_out_, sink);
}

ReplayError ReplayRig::run_lockstep(ReplaySink& control_sink, ReplaySink& vision_sink, std::uint32_t max_control) {
  for (;;) {
    const std::int64_t due = next_vision_due();
    if (due >= 0 && due <= static_cast<std::int64_t>(control_done())) {
      const ReplayError e = vision_step(vision_sink);
      if (e != ReplayError::ok) return e;
      continue;
    }
    if (due < 0 && vision_in_.error() != ReplayError::end_of_stream) return vision_in_.error();
    if (max_control != 0 && control_done() >= max_control) return ReplayError::ok;
    const ReplayError e = control_step(control_sink);
    if (e == ReplayError::end_of_stream) return ReplayError::ok;
    if (e != ReplayError::ok) return e;
  }
}

}  // namespace visforce::hal::replay
