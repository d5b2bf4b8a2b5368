#pragma once
// Test doubles of the HAL for the partition tests: encoders that report what the test sets,
// an analogue output and relays that record, a manual clock, a software watchdog, frame
// buffers, and the SCHUNK sensor node of the emulator (the real protocol) on an in-process CAN
// bus. The rig advances the bus and the node between partition steps, never inside them.

#include <memory>
#include <string>

#include "hal/posix/inproc_can_bus.hpp"
#include "kuka361/scaling.hpp"
#include "partitions/control_partition.hpp"
#include "partitions/vision_partition.hpp"
#include "robot/kuka361.hpp"
#include "sensors/schunk_node.hpp"
#include "tff/task_parser.hpp"
#include "visforce/hal/hal.hpp"

namespace visforce::test {

class FakeEncoders final : public hal::EncoderIn {
 public:
  hal::HalStatus read(hal::EncoderSample& out) override {
    for (std::size_t i = 0; i < hal::kEncoderChannels; ++i) {
      out.ticks[i] = hal::kuka361::ticks_from_joint(i, q(static_cast<int>(i)));
    }
    return fail ? hal::HalStatus::io_error : hal::HalStatus::ok;
  }
  JointVec q = JointVec::Zero();
  bool fail = false;
};

class RecordingAnalogOut final : public hal::AnalogOut {
 public:
  hal::HalStatus write(const hal::AnalogVolts& v) override {
    volts = v;
    ++writes;
    return fail ? hal::HalStatus::io_error : hal::HalStatus::ok;
  }
  bool fail = false;
  double max_abs_volts() const override { return 10.0; }
  /// The joint velocities the references command (controller joints).
  JointVec joint_velocities() const {
    JointVec qd;
    for (std::size_t i = 0; i < 6; ++i) qd(static_cast<int>(i)) = hal::kuka361::velocity_from_volts(i, volts[i]);
    return qd;
  }
  hal::AnalogVolts volts{};
  int writes = 0;
};

class RecordingIo final : public hal::DigitalIo {
 public:
  hal::HalStatus write_outputs(const hal::DigitalOutputs& o) override {
    out = o;
    return hal::HalStatus::ok;
  }
  hal::HalStatus read_inputs(hal::DigitalInputs& in) override {
    in = hal::DigitalInputs{};
    in.emergency_stop = emergency_stop;
    return hal::HalStatus::ok;
  }
  hal::DigitalOutputs out{};
  bool emergency_stop = false;
};

/// Stage stamps from the test's clock plus a scripted execution time per stage (µs), as the
/// emulator's lockstep clock charges them: stamp = cycle start + the sum of the stages so far.
class ScriptedStageClock final : public hal::StageClock {
 public:
  explicit ScriptedStageClock(const hal::Clock& clock) : clock_(clock) {}
  TimeUs cycle_start(hal::PartitionId p, TimeUs now) override {
    (void)now;
    start_[static_cast<int>(p)] = clock_.now_us();
    spent_[static_cast<int>(p)] = 0;
    return start_[static_cast<int>(p)];
  }
  TimeUs stage_end(hal::PartitionId p, std::uint8_t stage, std::uint32_t) override {
    const int i = static_cast<int>(p);
    spent_[i] += (i == 0 ? control_us[stage] : vision_us[stage]);
    return start_[i] + spent_[i];
  }
  TimeUs control_us[8] = {};
  TimeUs vision_us[8] = {};

 private:
  const hal::Clock& clock_;
  TimeUs start_[2] = {};
  TimeUs spent_[2] = {};
};

/// A configuration of the robot away from its singularities (wrist bent, elbow bent).
inline JointVec working_joints() {
  JointVec q;
  q << 0.1, 0.9, 1.3, 1.2, 0.9, 1.8;
  return q;
}

/// Everything the partitions need, with a program given as text.
struct PartitionRig {
  explicit PartitionRig(const std::string& program_text,
                        const partitions::SkillRegistry& skills = partitions::SkillRegistry{})
      : bus(hal::posix::InProcessCanBus::Config{}),
        fw_node(bus.attach("firmware")),
        sensor_node(bus.attach("schunk")),
        node(sensor_node) {
    program = std::make_unique<tff::Program>();
    tff::ParseError err;
    parsed = tff::parse_program(program_text.data(), program_text.size(), *program, err);
    parse_message = err.message;
    config.program = program.get();
    config.tool.T_ee_tcp = make_pose(rot_x(3.14159265358979323846), Vec3(0.0, 0.0, 300.0));
    config.force.calibration.tool.mass_kg = 0.0;
    config.camera.T_ee_cam = make_pose(rot_x(3.14159265358979323846), Vec3(55.0, 0.0, 100.0));
    encoders.q = working_joints();
    hal_ = std::make_unique<hal::Hal>(hal::Hal{clock, fw_node, analog, encoders, io, frames, watchdog, &stage_clock});
    control = std::make_unique<partitions::ControlPartition>(*hal_, channels, config, devices, skills);
    vision = std::make_unique<partitions::VisionPartition>(*hal_, channels, config, skills);
  }

  /// Lets the bus and the sensor node catch up with `t` (outside the partition steps).
  void run_bus(TimeUs t) {
    for (int i = 0; i < 4; ++i) {
      bus.advance_to(t);
      node.step(t);
    }
  }

  /// Control steps at 100 Hz from the current time up to (not including) `t_end`.
  void run_control_until(TimeUs t_end) {
    while (now < t_end) step_control();
  }

  void step_control() {
    run_bus(now);
    clock.set(now);
    control->step(now);
    now += 10'000;
  }

  /// Runs until the control partition is running its program (or 2 s passed).
  bool start() {
    while (now < 2'000'000 && control->phase() != partitions::ControlPhase::running) step_control();
    return control->phase() == partitions::ControlPhase::running;
  }

  hal::ManualClock clock;
  ScriptedStageClock stage_clock{clock};
  hal::posix::InProcessCanBus bus;
  hal::posix::InProcessCanBus::Node& fw_node;
  hal::posix::InProcessCanBus::Node& sensor_node;
  emu::SchunkNode node;
  FakeEncoders encoders;
  RecordingAnalogOut analog;
  RecordingIo io;
  hal::FrameBuffers<128 * 128> frames;
  hal::DeadlineWatchdog watchdog{50'000};
  std::unique_ptr<hal::Hal> hal_;
  partitions::Channels channels;
  std::unique_ptr<tff::Program> program;
  bool parsed = false;
  std::string parse_message;
  partitions::FirmwareConfig config;
  partitions::DeviceConfig devices;
  std::unique_ptr<partitions::ControlPartition> control;
  std::unique_ptr<partitions::VisionPartition> vision;
  TimeUs now = 0;
};

}  // namespace visforce::test
