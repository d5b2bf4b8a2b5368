#pragma once
// The emulated HAL backends (docs/emulator.md, "The runner"): what the partitions see through
// visforce::hal::Hal, backed by the World.
//
//   EncoderIn   the motor-side joint angles of the JointServo, turned into encoder ticks by
//               the hal/kuka361 scaling with the TRUE hardware signs;
//   AnalogOut   drive reference volts, turned back into joint velocities by the same scaling;
//   DigitalIo   drive enables and brakes (the servos move only when both are on), no
//               emergency stop;
//   Watchdog    kicked by the control partition; when it expires the emulated drives lose
//               power whatever the firmware does (the board's independent watchdog);
//   CanPort     a node of an InProcessCanBus with the SCHUNK sensor node on it (the real
//               protocol), fed with the true sensor load plus F/T noise;
//   FrameGrabber FrameBuffers filled by the camera renderer with exposure time stamps.
//
// The partition side and the world side exchange data through wait-free mailboxes, so that
// the same objects serve the lockstep scheduler (one thread) and the real-time one (a physics
// thread next to the partition threads). The CAN bus is not thread-safe: in real time both
// sides lock `can_mutex` around it.

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>

#include "hal/posix/inproc_can_bus.hpp"
#include "hal/posix/pausable_time.hpp"
#include "rt/latest_mailbox.hpp"
#include "runner/cost_model.hpp"
#include "runner/scenario.hpp"
#include "runner/world.hpp"
#include "sensors/ft_noise.hpp"
#include "sensors/schunk_node.hpp"
#include "visforce/hal/hal.hpp"

namespace visforce::emu {

/// Largest sub-image the emulated grabber holds (the XC55bb's full frame).
inline constexpr std::size_t kEmuFrameBytes = 640 * 480;
using EmuFrameBuffers = hal::FrameBuffers<kEmuFrameBytes>;

/// The simulated clock of lockstep, or in real time the emulated time of a PausableTimeBase
/// (the monotonic clock since the start, less the host stalls).
class EmuClock final : public hal::Clock {
 public:
  TimeUs now_us() const override;
  void set(TimeUs t) { sim_.store(t, std::memory_order_release); }
  /// `base` must outlive the clock's use.
  void use_time_base(const hal::posix::PausableTimeBase& base) { wall_.store(&base, std::memory_order_release); }

 private:
  std::atomic<TimeUs> sim_{0};
  std::atomic<const hal::posix::PausableTimeBase*> wall_{nullptr};
};

/// The partitions' stage stamps (hal/stage_clock.hpp).
///
/// Lockstep (simulated): a cycle starts at the partition's step time; every stage end adds the
/// stage's charged time (cost_model.hpp) and, for cycles inside the injection window, the
/// injected time of that stage (once per cycle). Deterministic; a partition's cycle may so run
/// past its next release (a slip, as on the board).
/// Real time: stamps from the clock; injected time is spent busy-waiting at the stage's end.
class EmuStageClock final : public hal::StageClock {
 public:
  explicit EmuStageClock(const hal::Clock& clock) : clock_(clock) {}

  void set_simulated(bool simulated) { simulated_ = simulated; }
  ControlCostTable control_costs{};
  VisionCostTable vision_costs{};
  TimingInjection inject{};

  TimeUs cycle_start(hal::PartitionId p, TimeUs now_us) override;
  TimeUs stage_end(hal::PartitionId p, std::uint8_t stage, std::uint32_t work) override;

  /// Charged time of the current (or last) cycle of `p` so far (µs).
  TimeUs charged_us(hal::PartitionId p) const { return cycles_[static_cast<int>(p)].charged; }
  /// Total injected time (µs) per partition.
  TimeUs injected_us(hal::PartitionId p) const { return cycles_[static_cast<int>(p)].injected_total; }

 private:
  struct Cycle {
    TimeUs start = 0;
    TimeUs charged = 0;
    std::uint32_t injected_mask = 0;
    bool inject = false;
    TimeUs injected_total = 0;
  };
  const hal::Clock& clock_;
  bool simulated_ = true;
  Cycle cycles_[2];
};

class EmuEncoders final : public hal::EncoderIn {
 public:
  hal::HalStatus read(hal::EncoderSample& out) override;
  /// World side: the encoders latched at time t.
  void latch(const JointVec& q_motor, TimeUs t, const hal::kuka361::JointSigns& hw_signs);

 private:
  rt::LatestMailbox<hal::EncoderSample> box_;
  hal::EncoderSample last_{};
};

class EmuAnalogOut final : public hal::AnalogOut {
 public:
  hal::HalStatus write(const hal::AnalogVolts& volts) override;
  double max_abs_volts() const override { return hal::kuka361::kMaxVolts; }
  /// World side: the newest references (false when nothing new since the last take).
  bool take(hal::AnalogVolts& out);

 private:
  rt::LatestMailbox<hal::AnalogVolts> box_;
  TimeUs writes_ = 0;
};

class EmuDigitalIo final : public hal::DigitalIo {
 public:
  hal::HalStatus write_outputs(const hal::DigitalOutputs& o) override;
  hal::HalStatus read_inputs(hal::DigitalInputs& out) override;
  hal::DigitalOutputs outputs() const;
  void set_emergency_stop(bool on) { estop_.store(on, std::memory_order_relaxed); }

 private:
  std::atomic<std::uint16_t> outputs_{0};
  std::atomic<bool> estop_{false};
};

class EmuWatchdog final : public hal::Watchdog {
 public:
  explicit EmuWatchdog(TimeUs timeout_us) : timeout_(timeout_us) {}
  void kick(TimeUs now_us) override { last_.store(now_us, std::memory_order_release); }
  bool expired(TimeUs now_us) const override {
    const TimeUs last = last_.load(std::memory_order_acquire);
    return last < 0 || now_us - last > timeout_;
  }
  TimeUs timeout_us() const override { return timeout_; }

 private:
  TimeUs timeout_;
  std::atomic<TimeUs> last_{-1};
};

/// A CanPort that forwards to a bus node, locking the bus's mutex when one is given.
class LockedCanPort final : public hal::CanPort {
 public:
  LockedCanPort(hal::CanPort& inner, std::mutex* m) : inner_(inner), m_(m) {}
  hal::HalStatus send(const hal::CanFrame& f, TimeUs deadline_us) override;
  hal::HalStatus receive(hal::CanFrame& out) override;
  hal::HalStatus set_filters(const hal::CanFilter* filters, std::size_t count) override;
  hal::CanBusState state() const override;
  hal::CanStats stats() const override;
  void set_mutex(std::mutex* m) { m_ = m; }

 private:
  hal::CanPort& inner_;
  std::mutex* m_;
};

/// A CAN frame as it went over the wire, for can.log.
struct CanLogEntry {
  hal::CanFrame frame{};
};

/// The devices around the world: HAL backends on the partition side, the bus with the sensor
/// node and the noise on the world side. One per run.
class EmuDevices {
 public:
  EmuDevices(const Scenario& s, World& world);

  hal::Hal& hal() { return hal_; }
  EmuClock& clock() { return clock_; }
  EmuStageClock& stage_clock() { return stage_clock_; }
  EmuFrameBuffers& frames() { return *frames_; }
  hal::posix::InProcessCanBus& bus() { return bus_; }
  SchunkNode& sensor_node() { return node_; }
  std::mutex& can_mutex() { return can_mutex_; }
  void enable_can_locking() { port_.set_mutex(&can_mutex_); }

  /// World side, after the world has advanced to t: relays and watchdog reach the servos, and
  /// with `apply_references` the newest drive references too; the encoders are latched; the
  /// sensor node gets the load.
  void sync(TimeUs t, bool apply_references = true);
  /// World side: runs the bus and the sensor node up to t (call with can_mutex held in real time).
  void run_can(TimeUs t);
  /// When the bus or the node next has something to do.
  TimeUs next_can_event() const;

  std::uint64_t can_frames() const { return bus_.frames_on_wire(); }
  std::uint64_t can_error_frames() const { return error_frames_; }
  /// Called for every frame on the wire (the bus tap), on the world side.
  void set_can_log(std::function<void(const hal::CanFrame&, TimeUs)> log) { can_log_ = std::move(log); }

 private:
  const Scenario& s_;
  World& world_;
  EmuClock clock_;
  EmuStageClock stage_clock_{clock_};
  EmuEncoders encoders_;
  EmuAnalogOut analog_;
  EmuDigitalIo io_;
  EmuWatchdog watchdog_{50'000};
  std::unique_ptr<EmuFrameBuffers> frames_;
  hal::posix::InProcessCanBus bus_;
  hal::posix::InProcessCanBus::Node& driver_node_;
  hal::posix::InProcessCanBus::Node& sensor_port_;
  LockedCanPort port_;
  SchunkNode node_;
  FtNoise noise_;
  bool noisy_ = true;
  hal::Hal hal_;
  std::function<void(const hal::CanFrame&, TimeUs)> can_log_;
  std::uint64_t error_frames_ = 0;
  std::mutex can_mutex_;
};

}  // namespace visforce::emu
