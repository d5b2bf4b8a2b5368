#include "pil/io_recorder.hpp"

#include <cstring>
#include <filesystem>
#include <stdexcept>

#include "replay/replay_rig.hpp"
#include "skills/registry.hpp"

namespace visforce::emu::pil {

using hal::replay::ByteWriter;
using hal::replay::Op;
using hal::replay::OutField;

namespace {

constexpr std::size_t kCallBufferBytes = 4u << 20;  // a group: far more than a 640 × 480 frame
constexpr std::size_t kOutBufferBytes = 1u << 20;

void put_status(ByteWriter& w, hal::HalStatus s) { w.u8(static_cast<std::uint8_t>(s)); }

}  // namespace

RecordStream::RecordStream(const std::string& calls_path, const std::string& out_path)
    : calls_file_(calls_path, std::ios::binary | std::ios::trunc),
      out_file_(out_path, std::ios::binary | std::ios::trunc),
      calls_buf_(kCallBufferBytes),
      out_buf_(kOutBufferBytes),
      calls_(calls_buf_.data(), calls_buf_.size()),
      out_(out_buf_.data(), out_buf_.size()),
      path_(calls_path) {
  if (!calls_file_ || !out_file_) throw std::runtime_error("--record-io: cannot create " + calls_path);
  std::vector<std::uint8_t> header(4096);
  const std::size_t n = hal::replay::write_output_header(header.data(), header.size());
  out_file_.write(reinterpret_cast<const char*>(header.data()), static_cast<std::streamsize>(n));
}

ByteWriter& RecordStream::call(Op op) {
  if (!open_) throw std::logic_error("--record-io: a HAL call outside a partition step (" + std::string(to_string(op)) + ")");
  calls_.u8(static_cast<std::uint8_t>(op));
  ++header_.calls;
  return calls_;
}

void RecordStream::open(std::uint32_t index, TimeUs t, std::uint32_t control_before) {
  if (open_) throw std::logic_error("--record-io: a step began before the previous one ended");
  calls_ = ByteWriter(calls_buf_.data(), calls_buf_.size());
  header_ = hal::replay::GroupHeader{};
  header_.index = index;
  header_.t_us = t;
  header_.control_before = control_before;
  out_.begin(index, t);
  open_ = true;
}

void RecordStream::close() {
  if (!open_) return;
  out_.put_i(OutField::replay_mismatches, 0);
  out_.put_i(OutField::pil_late, 0);
  out_.finish();
  if (calls_.overflow() || out_.overflow()) throw std::runtime_error("--record-io: a step's record overflowed its buffer");
  header_.bytes = static_cast<std::uint32_t>(calls_.size());
  std::uint8_t raw[hal::replay::kGroupHeaderBytes];
  ByteWriter hw(raw, sizeof raw);
  hal::replay::put_group_header(hw, header_);
  calls_file_.write(reinterpret_cast<const char*>(raw), sizeof raw);
  calls_file_.write(reinterpret_cast<const char*>(calls_buf_.data()), static_cast<std::streamsize>(calls_.size()));
  out_file_.write(reinterpret_cast<const char*>(out_.data()), static_cast<std::streamsize>(out_.size()));
  if (!calls_file_ || !out_file_) throw std::runtime_error("--record-io: writing " + path_ + " failed");
  if (header_.bytes > max_bytes_) max_bytes_ = header_.bytes;
  ++groups_;
  open_ = false;
}

// ---- the decorated devices ----

class RecClock final : public hal::Clock {
 public:
  RecClock(hal::Clock& inner, RecordStream& s) : inner_(inner), s_(s) {}
  TimeUs now_us() const override {
    const TimeUs t = inner_.now_us();
    s_.call(Op::clock_now).i64(t);
    return t;
  }

 private:
  hal::Clock& inner_;
  RecordStream& s_;
};

class RecCan final : public hal::CanPort {
 public:
  RecCan(hal::CanPort& inner, RecordStream& s) : inner_(inner), s_(s) {}
  hal::HalStatus send(const hal::CanFrame& f, TimeUs deadline_us) override {
    const hal::HalStatus st = inner_.send(f, deadline_us);
    ByteWriter& w = s_.call(Op::can_send);
    hal::replay::put_frame(w, f);
    w.i64(deadline_us);
    put_status(w, st);
    hal::replay::put_can_send(s_.out(), f, deadline_us, st);
    return st;
  }
  hal::HalStatus receive(hal::CanFrame& out) override {
    const hal::HalStatus st = inner_.receive(out);
    ByteWriter& w = s_.call(Op::can_receive);
    put_status(w, st);
    if (st == hal::HalStatus::ok) hal::replay::put_frame(w, out);
    return st;
  }
  hal::HalStatus set_filters(const hal::CanFilter* filters, std::size_t count) override {
    const hal::HalStatus st = inner_.set_filters(filters, count);
    ByteWriter& w = s_.call(Op::can_set_filters);
    w.u32(static_cast<std::uint32_t>(count));
    for (std::size_t i = 0; i < count; ++i) {
      w.u32(filters[i].id);
      w.u32(filters[i].mask);
    }
    put_status(w, st);
    hal::replay::put_can_filters(s_.out(), filters, count);
    return st;
  }
  hal::CanBusState state() const override {
    const hal::CanBusState st = inner_.state();
    s_.call(Op::can_state).u8(static_cast<std::uint8_t>(st));
    return st;
  }
  hal::CanStats stats() const override {
    const hal::CanStats st = inner_.stats();
    hal::replay::put_can_stats(s_.call(Op::can_stats), st);
    return st;
  }

 private:
  hal::CanPort& inner_;
  RecordStream& s_;
};

class RecAnalogOut final : public hal::AnalogOut {
 public:
  RecAnalogOut(hal::AnalogOut& inner, RecordStream& s) : inner_(inner), s_(s) {}
  hal::HalStatus write(const hal::AnalogVolts& volts) override {
    const hal::HalStatus st = inner_.write(volts);
    ByteWriter& w = s_.call(Op::analog_write);
    for (double v : volts) w.f64(v);
    put_status(w, st);
    for (double v : volts) s_.out().put_f(OutField::analog_volts, v);
    return st;
  }
  double max_abs_volts() const override {
    const double v = inner_.max_abs_volts();
    s_.call(Op::analog_max).f64(v);
    return v;
  }

 private:
  hal::AnalogOut& inner_;
  RecordStream& s_;
};

class RecEncoders final : public hal::EncoderIn {
 public:
  RecEncoders(hal::EncoderIn& inner, RecordStream& s) : inner_(inner), s_(s) {}
  hal::HalStatus read(hal::EncoderSample& out) override {
    const hal::HalStatus st = inner_.read(out);
    ByteWriter& w = s_.call(Op::encoders_read);
    put_status(w, st);
    hal::replay::put_encoder_sample(w, out);
    return st;
  }

 private:
  hal::EncoderIn& inner_;
  RecordStream& s_;
};

class RecDigitalIo final : public hal::DigitalIo {
 public:
  RecDigitalIo(hal::DigitalIo& inner, RecordStream& s) : inner_(inner), s_(s) {}
  hal::HalStatus write_outputs(const hal::DigitalOutputs& o) override {
    const hal::HalStatus st = inner_.write_outputs(o);
    ByteWriter& w = s_.call(Op::dio_write);
    w.u8(o.drive_enable_mask);
    w.u8(o.brake_release_mask);
    put_status(w, st);
    s_.out().put_i(OutField::dio_enable, o.drive_enable_mask);
    s_.out().put_i(OutField::dio_brake, o.brake_release_mask);
    return st;
  }
  hal::HalStatus read_inputs(hal::DigitalInputs& out) override {
    const hal::HalStatus st = inner_.read_inputs(out);
    ByteWriter& w = s_.call(Op::dio_read);
    put_status(w, st);
    w.u8(out.emergency_stop ? 1 : 0);
    w.u8(out.drive_fault_mask);
    return st;
  }

 private:
  hal::DigitalIo& inner_;
  RecordStream& s_;
};

class RecFrameGrabber final : public hal::FrameGrabber {
 public:
  RecFrameGrabber(hal::FrameGrabber& inner, RecordStream& s) : inner_(inner), s_(s) {}
  hal::HalStatus acquire_newest(hal::FrameView& out) override { return acquire(Op::frame_acquire, out, false); }
  bool release_processed(bool save) override {
    const bool handed = inner_.release_processed(save);
    ByteWriter& w = s_.call(Op::frame_release);
    w.u8(save ? 1 : 0);
    w.u8(handed ? 1 : 0);
    s_.out().put_i(OutField::frame_release_save, save ? 1 : 0);
    return handed;
  }
  hal::HalStatus acquire_save(hal::FrameView& out) override { return acquire(Op::frame_acquire_save, out, true); }
  void finish_save() override {
    inner_.finish_save();
    s_.call(Op::frame_finish_save);
  }
  hal::FrameGrabberStats stats() const override {
    const hal::FrameGrabberStats st = inner_.stats();
    hal::replay::put_grabber_stats(s_.call(Op::frame_stats), st);
    return st;
  }

 private:
  hal::HalStatus acquire(Op op, hal::FrameView& out, bool save) {
    const hal::HalStatus st = save ? inner_.acquire_save(out) : inner_.acquire_newest(out);
    ByteWriter& w = s_.call(op);
    put_status(w, st);
    if (st == hal::HalStatus::ok) {
      hal::replay::put_frame_view(w, out);
      // The replay hands the rows packed; the partition must see the same geometry.
      if (out.stride != out.width) throw std::runtime_error("--record-io: frames with stride != width are not supported");
    }
    return st;
  }
  hal::FrameGrabber& inner_;
  RecordStream& s_;
};

class RecWatchdog final : public hal::Watchdog {
 public:
  RecWatchdog(hal::Watchdog& inner, RecordStream& s) : inner_(inner), s_(s) {}
  void kick(TimeUs now_us) override {
    inner_.kick(now_us);
    s_.call(Op::watchdog_kick).i64(now_us);
    s_.out().put_i(OutField::watchdog_kick, now_us);
  }
  bool expired(TimeUs now_us) const override {
    const bool e = inner_.expired(now_us);
    ByteWriter& w = s_.call(Op::watchdog_expired);
    w.i64(now_us);
    w.u8(e ? 1 : 0);
    return e;
  }
  TimeUs timeout_us() const override {
    const TimeUs t = inner_.timeout_us();
    s_.call(Op::watchdog_timeout).i64(t);
    return t;
  }

 private:
  hal::Watchdog& inner_;
  RecordStream& s_;
};

class RecordingBundle {
 public:
  RecordingBundle(hal::Hal& inner, RecordStream& s)
      : clock_(inner.clock, s),
        can_(inner.can, s),
        analog_(inner.analog_out, s),
        encoders_(inner.encoders, s),
        io_(inner.digital_io, s),
        frames_(inner.frame_grabber, s),
        watchdog_(inner.watchdog, s),
        hal_{clock_, can_, analog_, encoders_, io_, frames_, watchdog_} {}
  hal::Hal& hal() { return hal_; }

 private:
  RecClock clock_;
  RecCan can_;
  RecAnalogOut analog_;
  RecEncoders encoders_;
  RecDigitalIo io_;
  RecFrameGrabber frames_;
  RecWatchdog watchdog_;
  hal::Hal hal_;
};

// ---- IoRecorder ----

namespace {

std::string prepared(const std::string& dir) {
  std::filesystem::create_directories(dir);
  return dir;
}

}  // namespace

IoRecorder::IoRecorder(const std::string& dir, hal::Hal& inner, const partitions::FirmwareConfig& config,
                       const partitions::DeviceConfig& devices, const RecordingInfo& info)
    : dir_(prepared(dir)),
      config_(config),
      devices_(devices),
      info_(info),
      control_stream_(dir + "/control.bin", dir + "/control_out.bin"),
      vision_stream_(dir + "/vision.bin", dir + "/vision_out.bin"),
      control_(std::make_unique<RecordingBundle>(inner, control_stream_)),
      vision_(std::make_unique<RecordingBundle>(inner, vision_stream_)) {
  if (config.program == nullptr) throw std::runtime_error("--record-io: the firmware has no program");
  const skills::SkillParameters& p = skills::skill_parameters();
  skill_parameters_.resize(sizeof p);
  std::memcpy(skill_parameters_.data(), &p, sizeof p);
  control_stream_.open(0, 0, 0);  // the construction groups
  vision_stream_.open(0, 0, 0);
}

IoRecorder::~IoRecorder() = default;

hal::Hal& IoRecorder::control_hal() { return control_->hal(); }
hal::Hal& IoRecorder::vision_hal() { return vision_->hal(); }

void IoRecorder::close_construction(RecordStream& s) {
  if (s.groups() == 0 && s.is_open()) s.close();
}

void IoRecorder::begin_control(TimeUs t) {
  close_construction(control_stream_);
  control_stream_.open(control_steps_ + 1, t, control_steps_);
}

void IoRecorder::end_control(const partitions::ControlPartition& control) {
  hal::replay::put_control_state(control_stream_.out(), control);
  control_stream_.close();
  ++control_steps_;
}

void IoRecorder::begin_vision(TimeUs t) {
  close_construction(vision_stream_);
  vision_stream_.open(vision_steps_ + 1, t, control_steps_);
}

void IoRecorder::end_vision(const partitions::VisionPartition& vision) {
  hal::replay::put_vision_state(vision_stream_.out(), vision);
  vision_stream_.close();
  ++vision_steps_;
}

void IoRecorder::finish() {
  if (finished_) return;
  finished_ = true;
  close_construction(control_stream_);
  close_construction(vision_stream_);
  hal::replay::SetupHeader h = hal::replay::local_setup_layout();
  h.control_period_us = info_.control_period_us;
  h.vision_period_us = info_.vision_period_us;
  h.control_steps = control_steps_;
  h.vision_steps = vision_steps_;
  h.max_control_group = control_stream_.max_group_bytes();
  h.max_vision_group = vision_stream_.max_group_bytes();
  std::strncpy(h.scenario, info_.scenario.c_str(), sizeof h.scenario - 1);
  std::vector<std::uint8_t> raw(hal::replay::kSetupHeaderBytes);
  ByteWriter w(raw.data(), raw.size());
  hal::replay::put_setup_header(w, h);
  std::ofstream f(dir_ + "/setup.bin", std::ios::binary | std::ios::trunc);
  f.write(reinterpret_cast<const char*>(raw.data()), static_cast<std::streamsize>(raw.size()));
  f.write(reinterpret_cast<const char*>(&config_), h.config_prefix_bytes);
  f.write(reinterpret_cast<const char*>(config_.frame_origin), h.frame_origin_bytes);
  f.write(reinterpret_cast<const char*>(&devices_), h.device_config_bytes);
  f.write(reinterpret_cast<const char*>(config_.program), h.program_bytes);
  f.write(reinterpret_cast<const char*>(skill_parameters_.data()), static_cast<std::streamsize>(skill_parameters_.size()));
  if (!f) throw std::runtime_error("--record-io: writing " + dir_ + "/setup.bin failed");
}

}  // namespace visforce::emu::pil
