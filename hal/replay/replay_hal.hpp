#pragma once
// A HAL bundle that answers from a recording (io_format.hpp): each call the partition makes is
// checked against the next recorded call and gets the recorded answer; what the partition hands
// to its devices (CAN frames, drive volts, relays, watchdog kicks) goes into an OutputRecord.
// Static: no allocation; frame pixels stay in the caller's group buffer.
//
// A call that does not match the recording (another operation than the one recorded, or
// calls left over at the end of the step) is a mismatch: the rest of the step gets neutral
// answers (CAN empty, encoders io_error, the step's time from the clock) and the count is part
// of the step's outputs, so a diverging replay cannot pass as equal.

#include <cstddef>
#include <cstdint>

#include "replay/io_format.hpp"
#include "replay/out_fields.hpp"
#include "visforce/hal/hal.hpp"

namespace visforce::hal::replay {

/// The recorded calls of one step and where its outputs go.
class ReplayCursor {
 public:
  void begin(const std::uint8_t* calls, std::size_t bytes, TimeUs t_us, OutputRecord* out);
  /// The payload of the next call when it is `op`; otherwise counts a mismatch and returns false.
  bool expect(Op op);
  /// Ends the step: recorded calls that were not made count as a mismatch.
  std::uint32_t end();
  ByteReader& reader() { return r_; }
  OutputRecord* out() { return out_; }
  TimeUs t_us() const { return t_; }
  std::uint32_t mismatches() const { return mismatches_; }
  /// The first mismatch of the step: what was recorded and what was called.
  Op first_recorded() const { return first_recorded_; }
  Op first_called() const { return first_called_; }

 private:
  ByteReader r_;
  OutputRecord* out_ = nullptr;
  TimeUs t_ = 0;
  std::uint32_t mismatches_ = 0;
  bool poisoned_ = false;
  Op first_recorded_ = Op::clock_now;
  Op first_called_ = Op::clock_now;
};

class ReplayClock final : public Clock {
 public:
  explicit ReplayClock(ReplayCursor& c) : c_(c) {}
  TimeUs now_us() const override;

 private:
  ReplayCursor& c_;
};

class ReplayCan final : public CanPort {
 public:
  explicit ReplayCan(ReplayCursor& c) : c_(c) {}
  HalStatus send(const CanFrame& frame, TimeUs deadline_us) override;
  HalStatus receive(CanFrame& out) override;
  HalStatus set_filters(const CanFilter* filters, std::size_t count) override;
  CanBusState state() const override;
  CanStats stats() const override;

 private:
  ReplayCursor& c_;
};

class ReplayAnalogOut final : public AnalogOut {
 public:
  explicit ReplayAnalogOut(ReplayCursor& c) : c_(c) {}
  HalStatus write(const AnalogVolts& volts) override;
  double max_abs_volts() const override;

 private:
  ReplayCursor& c_;
};

class ReplayEncoders final : public EncoderIn {
 public:
  explicit ReplayEncoders(ReplayCursor& c) : c_(c) {}
  HalStatus read(EncoderSample& out) override;

 private:
  ReplayCursor& c_;
};

class ReplayDigitalIo final : public DigitalIo {
 public:
  explicit ReplayDigitalIo(ReplayCursor& c) : c_(c) {}
  HalStatus write_outputs(const DigitalOutputs& outputs) override;
  HalStatus read_inputs(DigitalInputs& out) override;

 private:
  ReplayCursor& c_;
};

class ReplayFrameGrabber final : public FrameGrabber {
 public:
  explicit ReplayFrameGrabber(ReplayCursor& c) : c_(c) {}
  HalStatus acquire_newest(FrameView& out) override;
  bool release_processed(bool save) override;
  HalStatus acquire_save(FrameView& out) override;
  void finish_save() override;
  FrameGrabberStats stats() const override;

 private:
  ReplayCursor& c_;
};

class ReplayWatchdog final : public Watchdog {
 public:
  explicit ReplayWatchdog(ReplayCursor& c) : c_(c) {}
  void kick(TimeUs now_us) override;
  bool expired(TimeUs now_us) const override;
  TimeUs timeout_us() const override;

 private:
  ReplayCursor& c_;
};

/// The seven devices over one cursor, as the Hal bundle a partition is built with.
class ReplayHal {
 public:
  // Out of line, so that host code built with RTTI (UBSan's vptr check) never touches the
  // devices' types, whose typeinfo this library (built without RTTI) does not provide.
  ReplayHal();
  ~ReplayHal();
  ReplayHal(const ReplayHal&) = delete;
  ReplayHal& operator=(const ReplayHal&) = delete;

  Hal& hal() { return hal_; }
  ReplayCursor& cursor() { return cursor_; }

 private:
  ReplayCursor cursor_;
  ReplayClock clock_{cursor_};
  ReplayCan can_{cursor_};
  ReplayAnalogOut analog_{cursor_};
  ReplayEncoders encoders_{cursor_};
  ReplayDigitalIo io_{cursor_};
  ReplayFrameGrabber frames_{cursor_};
  ReplayWatchdog watchdog_{cursor_};
  Hal hal_{clock_, can_, analog_, encoders_, io_, frames_, watchdog_};
};

}  // namespace visforce::hal::replay
