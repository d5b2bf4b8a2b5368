#pragma once
// Stand-in devices for the partitions on a board that has no drivers for them yet (QEMU's
// mps2-an500 has no CAN controller, DACs, encoders or camera): each implements its HAL
// interface the way an unconnected device behaves. A CAN bus with no sensor on it accepts
// frames and never answers; the DACs accept references; the encoders report the robot at rest
// at its calibration position; the relays report no emergency stop and no drive fault; the
// frame grabber never completes a frame.

#include <cstddef>
#include <cstdint>

#include "kuka361/scaling.hpp"
#include "run_loop.hpp"
#include "visforce/hal/analog_out.hpp"
#include "visforce/hal/can_port.hpp"
#include "visforce/hal/clock.hpp"
#include "visforce/hal/digital_io.hpp"
#include "visforce/hal/encoder_in.hpp"
#include "visforce/hal/frame_grabber.hpp"

namespace visforce::board {

/// The SysTick time base of the run loop.
class RunLoopClock final : public hal::Clock {
 public:
  TimeUs now_us() const override { return run_loop::now_us(); }
};

/// A bus on which nobody answers.
class NullCanPort final : public hal::CanPort {
 public:
  hal::HalStatus send(const hal::CanFrame&, TimeUs) override {
    ++stats_.tx_frames;
    return hal::HalStatus::ok;
  }
  hal::HalStatus receive(hal::CanFrame&) override { return hal::HalStatus::empty; }
  hal::HalStatus set_filters(const hal::CanFilter*, std::size_t) override { return hal::HalStatus::ok; }
  hal::CanBusState state() const override { return hal::CanBusState::error_active; }
  hal::CanStats stats() const override { return stats_; }

 private:
  hal::CanStats stats_{};
};

class NullAnalogOut final : public hal::AnalogOut {
 public:
  hal::HalStatus write(const hal::AnalogVolts&) override { return hal::HalStatus::ok; }
  double max_abs_volts() const override { return hal::kuka361::kMaxVolts; }
};

/// Encoders of a robot at rest at the encoder offsets (q_hw = 0).
class HeldEncoders final : public hal::EncoderIn {
 public:
  hal::HalStatus read(hal::EncoderSample& out) override {
    for (std::size_t i = 0; i < hal::kEncoderChannels; ++i) {
      out.ticks[i] = hal::kuka361::kAxesParameters[i].encoder_offset;
    }
    out.stamp_us = run_loop::now_us();
    return hal::HalStatus::ok;
  }
};

class NullDigitalIo final : public hal::DigitalIo {
 public:
  hal::HalStatus write_outputs(const hal::DigitalOutputs&) override { return hal::HalStatus::ok; }
  hal::HalStatus read_inputs(hal::DigitalInputs& out) override {
    out = hal::DigitalInputs{};
    return hal::HalStatus::ok;
  }
};

/// Three buffers for the 64 × 128 corner sub-image of §7.4 (the smallest the book grabs).
using SmallFrameBuffers = hal::FrameBuffers<64 * 128>;

}  // namespace visforce::board
