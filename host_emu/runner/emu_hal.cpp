#include "runner/emu_hal.hpp"

#include <cmath>

#include "kuka361/drives.hpp"
#include "kuka361/scaling.hpp"

namespace visforce::emu {

TimeUs EmuClock::now_us() const {
  if (const auto* base = wall_.load(std::memory_order_acquire)) return base->now_us();
  return sim_.load(std::memory_order_acquire);
}

TimeUs EmuStageClock::cycle_start(hal::PartitionId p, TimeUs now_us) {
  Cycle& c = cycles_[static_cast<int>(p)];
  c.start = simulated_ ? now_us : clock_.now_us();
  c.charged = 0;
  c.injected_mask = 0;
  c.inject = inject.active(now_us);
  return c.start;
}

TimeUs EmuStageClock::stage_end(hal::PartitionId p, std::uint8_t stage, std::uint32_t work) {
  Cycle& c = cycles_[static_cast<int>(p)];
  const bool control = p == hal::PartitionId::control;
  TimeUs extra = 0;
  const std::size_t n = control ? rt::kControlBudget.kStages : rt::kVisionBudget.kStages;
  if (c.inject && stage < n && (c.injected_mask & (1u << stage)) == 0u) {
    c.injected_mask |= 1u << stage;
    extra = control ? inject.control_us[stage] : inject.vision_us[stage];
    c.injected_total += extra;
  }
  if (!simulated_) {
    // Real time: spend the injected time here (the stage really takes longer).
    const TimeUs until = clock_.now_us() + extra;
    while (extra > 0 && clock_.now_us() < until) {
    }
    return clock_.now_us();
  }
  const std::uint32_t cost = control
                                 ? control_stage_cost_us(control_costs, static_cast<rt::ControlStage>(stage), work)
                                 : vision_stage_cost_us(vision_costs, static_cast<rt::VisionStage>(stage), work);
  c.charged += static_cast<TimeUs>(cost) + extra;
  return c.start + c.charged;
}

hal::HalStatus EmuEncoders::read(hal::EncoderSample& out) {
  const rt::ReadInfo info = box_.fetch(0, INT64_MAX);
  if (info.status == rt::ReadStatus::no_data) return hal::HalStatus::not_ready;
  out = box_.value();
  return hal::HalStatus::ok;
}

void EmuEncoders::latch(const JointVec& q_motor, TimeUs t, const hal::kuka361::JointSigns& hw_signs) {
  hal::EncoderSample& s = box_.write_slot();
  for (std::size_t i = 0; i < hal::kEncoderChannels; ++i) {
    s.ticks[i] = hal::kuka361::ticks_from_joint(i, q_motor(static_cast<int>(i)), hw_signs);
  }
  s.stamp_us = t;
  box_.publish(t);
}

hal::HalStatus EmuAnalogOut::write(const hal::AnalogVolts& volts) {
  hal::AnalogVolts v = volts;
  for (double& x : v) {
    if (!std::isfinite(x)) return hal::HalStatus::invalid_argument;
    x = std::clamp(x, -hal::kuka361::kMaxVolts, hal::kuka361::kMaxVolts);
  }
  box_.write(v, ++writes_);
  return hal::HalStatus::ok;
}

bool EmuAnalogOut::take(hal::AnalogVolts& out) {
  const rt::ReadInfo info = box_.fetch(0, INT64_MAX);
  if (!info.is_new) return false;
  out = box_.value();
  return true;
}

hal::HalStatus EmuDigitalIo::write_outputs(const hal::DigitalOutputs& o) {
  outputs_.store(static_cast<std::uint16_t>(o.drive_enable_mask | (o.brake_release_mask << 8)), std::memory_order_release);
  return hal::HalStatus::ok;
}

hal::HalStatus EmuDigitalIo::read_inputs(hal::DigitalInputs& out) {
  out = hal::DigitalInputs{};
  out.emergency_stop = estop_.load(std::memory_order_relaxed);
  return hal::HalStatus::ok;
}

hal::DigitalOutputs EmuDigitalIo::outputs() const {
  const std::uint16_t v = outputs_.load(std::memory_order_acquire);
  return hal::DigitalOutputs{static_cast<std::uint8_t>(v & 0xFF), static_cast<std::uint8_t>(v >> 8)};
}

namespace {
template <class F>
auto locked(std::mutex* m, F f) {
  if (m == nullptr) return f();
  std::lock_guard<std::mutex> g(*m);
  return f();
}
}  // namespace

hal::HalStatus LockedCanPort::send(const hal::CanFrame& f, TimeUs deadline_us) {
  return locked(m_, [&] { return inner_.send(f, deadline_us); });
}
hal::HalStatus LockedCanPort::receive(hal::CanFrame& out) {
  return locked(m_, [&] { return inner_.receive(out); });
}
hal::HalStatus LockedCanPort::set_filters(const hal::CanFilter* filters, std::size_t count) {
  return locked(m_, [&] { return inner_.set_filters(filters, count); });
}
hal::CanBusState LockedCanPort::state() const {
  return locked(m_, [&] { return inner_.state(); });
}
hal::CanStats LockedCanPort::stats() const {
  return locked(m_, [&] { return inner_.stats(); });
}

namespace {
hal::posix::InProcessCanBus::Config bus_config(const Scenario& s) {
  hal::posix::InProcessCanBus::Config c;
  c.bitrate = static_cast<std::uint32_t>(s.runner.can_bitrate);
  c.seed = s.runner.seed;
  return c;
}

FtNoiseProfile noise_profile(const Scenario& s) {
  return s.sensor.noise == "digital" ? FtNoiseProfile::digital() : FtNoiseProfile::book();
}
}  // namespace

EmuDevices::EmuDevices(const Scenario& s, World& world)
    : s_(s),
      world_(world),
      frames_(std::make_unique<EmuFrameBuffers>()),
      bus_(bus_config(s)),
      driver_node_(bus_.attach("firmware")),
      sensor_port_(bus_.attach("schunk")),
      port_(driver_node_, nullptr),
      node_(sensor_port_),
      noise_(noise_profile(s), s.runner.seed * 0x9E3779B97F4A7C15ull + 3ull),
      noisy_(s.sensor.noise != "none"),
      hal_{clock_, port_, analog_, encoders_, io_, *frames_, watchdog_, &stage_clock_} {
  bus_.set_tap([this](const hal::CanFrame& f, const hal::posix::InProcessCanBus::Node&) {
    if (f.is_error()) ++error_frames_;
    if (can_log_) can_log_(f, f.timestamp_us);
  });
}

void EmuDevices::sync(TimeUs t, bool apply_references) {
  // Relays and the hardware watchdog decide whether the servos get the references at all.
  const hal::DigitalOutputs o = io_.outputs();
  const bool powered = o.drive_enable_mask == hal::kuka361::kAllAxes &&
                       o.brake_release_mask == hal::kuka361::kAllAxes && !watchdog_.expired(t);
  world_.set_powered(powered);
  hal::AnalogVolts v;
  if (apply_references && analog_.take(v)) {
    JointVec qd;
    for (std::size_t i = 0; i < hal::kuka361::kAxes; ++i) {
      qd(static_cast<int>(i)) = hal::kuka361::velocity_from_volts(i, v[i], s_.robot.hardware_signs);
    }
    world_.command(qd);
  }
  encoders_.latch(world_.state().q_motor, t, s_.robot.hardware_signs);
  // The sensor measures its load plus noise, quantised to its resolution (§3.4).
  Wrench W = world_.state().W_fs;
  if (noisy_) W = noise_.quantise(W + noise_.sample(t));
  node_.set_wrench(W);
}

void EmuDevices::run_can(TimeUs t) {
  // The sensor answers within the same instant as far as the bus lets it.
  for (int i = 0; i < 8; ++i) {
    bus_.advance_to(t);
    node_.step(t);
    const auto next = bus_.next_event_us();
    const auto due = node_.next_event_us();
    if ((!next || *next > t) && (!due || *due > t)) break;
  }
}

TimeUs EmuDevices::next_can_event() const {
  TimeUs next = INT64_MAX;
  if (const auto b = bus_.next_event_us()) next = std::min(next, *b);
  if (const auto n = node_.next_event_us()) next = std::min(next, *n);
  return next;
}

}  // namespace visforce::emu
