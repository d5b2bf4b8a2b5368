#include "replay/replay_hal.hpp"

namespace visforce::hal::replay {

ReplayHal::ReplayHal() = default;
ReplayHal::~ReplayHal() = default;

void ReplayCursor::begin(const std::uint8_t* calls, std::size_t bytes, TimeUs t_us, OutputRecord* out) {
  r_ = ByteReader(calls, bytes);
  out_ = out;
  t_ = t_us;
  mismatches_ = 0;
  poisoned_ = false;
}

bool ReplayCursor::expect(Op op) {
  if (poisoned_) return false;
  const auto recorded = static_cast<Op>(r_.peek());
  if (r_.at_end() || recorded != op) {
    poisoned_ = true;
    ++mismatches_;
    first_recorded_ = r_.at_end() ? Op{} : recorded;
    first_called_ = op;
    return false;
  }
  r_.u8();
  return true;
}

std::uint32_t ReplayCursor::end() {
  if (!poisoned_ && (!r_.at_end() || r_.underflow())) {
    ++mismatches_;
    first_recorded_ = static_cast<Op>(r_.peek());
    first_called_ = Op{};
  }
  poisoned_ = true;
  return mismatches_;
}

namespace {

HalStatus status_of(ByteReader& r) { return static_cast<HalStatus>(r.u8()); }

}  // namespace

TimeUs ReplayClock::now_us() const { return c_.expect(Op::clock_now) ? c_.reader().i64() : c_.t_us(); }

HalStatus ReplayCan::send(const CanFrame& frame, TimeUs deadline_us) {
  HalStatus s = HalStatus::ok;
  if (c_.expect(Op::can_send)) {
    ByteReader& r = c_.reader();
    get_frame(r);
    r.i64();
    s = status_of(r);
  }
  if (c_.out() != nullptr) put_can_send(*c_.out(), frame, deadline_us, s);
  return s;
}

HalStatus ReplayCan::receive(CanFrame& out) {
  if (!c_.expect(Op::can_receive)) return HalStatus::empty;
  ByteReader& r = c_.reader();
  const HalStatus s = status_of(r);
  if (s == HalStatus::ok) out = get_frame(r);
  return s;
}

HalStatus ReplayCan::set_filters(const CanFilter* filters, std::size_t count) {
  HalStatus s = HalStatus::ok;
  if (c_.expect(Op::can_set_filters)) {
    ByteReader& r = c_.reader();
    const std::uint32_t n = r.u32();
    for (std::uint32_t i = 0; i < n; ++i) {
      r.u32();
      r.u32();
    }
    s = status_of(r);
  }
  if (c_.out() != nullptr) put_can_filters(*c_.out(), filters, count);
  return s;
}

CanBusState ReplayCan::state() const {
  return c_.expect(Op::can_state) ? static_cast<CanBusState>(c_.reader().u8()) : CanBusState::stopped;
}

CanStats ReplayCan::stats() const { return c_.expect(Op::can_stats) ? get_can_stats(c_.reader()) : CanStats{}; }

HalStatus ReplayAnalogOut::write(const AnalogVolts& volts) {
  HalStatus s = HalStatus::ok;
  if (c_.expect(Op::analog_write)) {
    ByteReader& r = c_.reader();
    for (std::size_t i = 0; i < kAnalogChannels; ++i) r.f64();
    s = status_of(r);
  }
  if (c_.out() != nullptr) {
    for (double v : volts) c_.out()->put_f(OutField::analog_volts, v);
  }
  return s;
}

double ReplayAnalogOut::max_abs_volts() const { return c_.expect(Op::analog_max) ? c_.reader().f64() : 0.0; }

HalStatus ReplayEncoders::read(EncoderSample& out) {
  if (!c_.expect(Op::encoders_read)) return HalStatus::io_error;
  ByteReader& r = c_.reader();
  const HalStatus s = status_of(r);
  out = get_encoder_sample(r);
  return s;
}

HalStatus ReplayDigitalIo::write_outputs(const DigitalOutputs& outputs) {
  HalStatus s = HalStatus::ok;
  if (c_.expect(Op::dio_write)) {
    ByteReader& r = c_.reader();
    r.u8();
    r.u8();
    s = status_of(r);
  }
  if (c_.out() != nullptr) {
    c_.out()->put_i(OutField::dio_enable, outputs.drive_enable_mask);
    c_.out()->put_i(OutField::dio_brake, outputs.brake_release_mask);
  }
  return s;
}

HalStatus ReplayDigitalIo::read_inputs(DigitalInputs& out) {
  if (!c_.expect(Op::dio_read)) return HalStatus::io_error;
  ByteReader& r = c_.reader();
  const HalStatus s = status_of(r);
  out.emergency_stop = r.u8() != 0;
  out.drive_fault_mask = r.u8();
  return s;
}

HalStatus ReplayFrameGrabber::acquire_newest(FrameView& out) {
  if (!c_.expect(Op::frame_acquire)) return HalStatus::empty;
  ByteReader& r = c_.reader();
  const HalStatus s = status_of(r);
  if (s == HalStatus::ok) out = get_frame_view(r);
  return s;
}

bool ReplayFrameGrabber::release_processed(bool save) {
  bool handed = false;
  if (c_.expect(Op::frame_release)) {
    ByteReader& r = c_.reader();
    r.u8();
    handed = r.u8() != 0;
  }
  if (c_.out() != nullptr) c_.out()->put_i(OutField::frame_release_save, save ? 1 : 0);
  return handed;
}

HalStatus ReplayFrameGrabber::acquire_save(FrameView& out) {
  if (!c_.expect(Op::frame_acquire_save)) return HalStatus::empty;
  ByteReader& r = c_.reader();
  const HalStatus s = status_of(r);
  if (s == HalStatus::ok) out = get_frame_view(r);
  return s;
}

void ReplayFrameGrabber::finish_save() { c_.expect(Op::frame_finish_save); }

FrameGrabberStats ReplayFrameGrabber::stats() const {
  return c_.expect(Op::frame_stats) ? get_grabber_stats(c_.reader()) : FrameGrabberStats{};
}

void ReplayWatchdog::kick(TimeUs now_us) {
  if (c_.expect(Op::watchdog_kick)) c_.reader().i64();
  if (c_.out() != nullptr) c_.out()->put_i(OutField::watchdog_kick, now_us);
}

bool ReplayWatchdog::expired(TimeUs now_us) const {
  if (!c_.expect(Op::watchdog_expired)) return true;
  ByteReader& r = c_.reader();
  r.i64();
  (void)now_us;
  return r.u8() != 0;
}

TimeUs ReplayWatchdog::timeout_us() const { return c_.expect(Op::watchdog_timeout) ? c_.reader().i64() : 0; }

}  // namespace visforce::hal::replay
