#pragma once
// Replay of a recording (io_format.hpp) through the real partitions: the configuration from
// setup.bin, both partitions built over ReplayHals, one group per step, the outputs of every
// step written to a sink. The same code runs in the host replay (host_emu/pil/replay_main.cpp),
// in the callgrind and Google Benchmark drivers (test/timing) and in the processor-in-the-loop
// image on QEMU's Cortex-M7 (test/target/pil_firmware.cpp). Static: no allocation; the caller
// owns the group buffers (large for vision: a frame per group) and the sources and sinks.
//
// Order. A vision group carries the number of control steps that had completed when it ran in
// the emulator (control_before). The host replay runs a vision step as soon as that many
// control steps are done, which is the emulator's lockstep order. On the board the run loop
// releases the steps; vision_step() notes in its outputs (pil_late) when the control steps done
// before or after it differ from the recording, i.e. when the two partitions did not exchange
// their mailboxes at the same points as in the emulator.

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <optional>

#include "partitions/control_partition.hpp"
#include "partitions/vision_partition.hpp"
#include "replay/io_format.hpp"
#include "replay/out_fields.hpp"
#include "replay/replay_hal.hpp"

namespace visforce::hal::replay {

enum class ReplayError : std::uint8_t {
  ok = 0,
  end_of_stream,     ///< no more groups (not an error at the end of a replay)
  read_failed,       ///< the source delivered fewer bytes than the file promised
  bad_magic,         ///< not a recording (or not at a group boundary)
  bad_version,       ///< another version of the format
  layout_mismatch,   ///< the recording's configuration structures have another layout
  group_too_large,   ///< a group does not fit the caller's buffer
  output_overflow,   ///< a step's outputs do not fit the output buffer
  write_failed,      ///< the sink refused the outputs
  not_started,       ///< step before start()
};
const char* to_string(ReplayError e);

/// Where recorded bytes come from (a host file, semihosting).
class ReplaySource {
 public:
  /// Reads up to `n` bytes; returns how many (0 at the end or on error).
  virtual std::size_t read(void* dst, std::size_t n) = 0;

 protected:
  ~ReplaySource() = default;
};

/// A recording already in memory (a test, a benchmark, an image with the recording linked in).
class MemorySource final : public ReplaySource {
 public:
  MemorySource(const std::uint8_t* data, std::size_t size) : data_(data), size_(size) {}
  // Inline (no key function): host code built with RTTI, e.g. under UBSan's vptr check, then
  // gets the typeinfo the firmware-side library (built without RTTI) does not provide.
  std::size_t read(void* dst, std::size_t n) override {
    const std::size_t k = n < size_ - pos_ ? n : size_ - pos_;
    if (k > 0) std::memcpy(dst, data_ + pos_, k);
    pos_ += k;
    return k;
  }

 private:
  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t pos_ = 0;
};

/// Where the outputs go.
class ReplaySink {
 public:
  virtual bool write(const void* src, std::size_t n) = 0;

 protected:
  ~ReplaySink() = default;
};

/// Reads exactly `n` bytes (looping over short reads).
bool read_exact(ReplaySource& src, void* dst, std::size_t n);

/// One partition's stream of groups, read one at a time into a caller buffer.
class GroupStream {
 public:
  GroupStream(ReplaySource& src, std::uint8_t* buffer, std::size_t capacity)
      : src_(src), buf_(buffer), cap_(capacity) {}
  /// The next group (read now if not yet read), or null at the end or on an error (error()).
  const GroupHeader* peek();
  /// The peeked group has been used; the next peek() reads the following one.
  void consume() { have_ = false; }
  const std::uint8_t* payload() const { return buf_; }
  ReplayError error() const { return error_; }

 private:
  ReplaySource& src_;
  std::uint8_t* buf_;
  std::size_t cap_;
  GroupHeader header_{};
  bool have_ = false;
  ReplayError error_ = ReplayError::ok;
};

/// Cost of the partition steps alone (not the reading of their groups), in the units of the
/// clock given to ReplayRig::set_step_clock (core clock cycles on the board).
struct StepCost {
  std::uint32_t steps = 0;
  std::uint64_t total = 0;
  std::uint64_t min = 0;
  std::uint64_t max = 0;
  void add(std::uint64_t v) {
    if (steps == 0 || v < min) min = v;
    if (v > max) max = v;
    total += v;
    ++steps;
  }
};

/// What setup.bin carries, in storage the caller places (static on the board).
struct ReplaySetup {
  SetupHeader header{};
  partitions::FirmwareConfig config{};
  partitions::DeviceConfig devices{};
  tff::Program program{};
};

/// The layout this build would write (and accepts).
SetupHeader local_setup_layout();
/// Reads setup.bin into `out` (and the skill parameters into skills::skill_parameters()).
ReplayError load_setup(ReplaySource& src, ReplaySetup& out);

class ReplayRig {
 public:
  /// Output buffers: one per partition (they may run in different contexts).
  ReplayRig(const ReplaySetup& setup, GroupStream& control_in, GroupStream& vision_in, std::uint8_t* control_out,
            std::size_t control_out_bytes, std::uint8_t* vision_out, std::size_t vision_out_bytes);
  ReplayRig(const ReplayRig&) = delete;
  ReplayRig& operator=(const ReplayRig&) = delete;

  /// Builds both partitions on the construction groups and writes their output records (and
  /// first the output file headers) to the sinks.
  ReplayError start(ReplaySink& control_sink, ReplaySink& vision_sink);
  /// The next control group: step, outputs to `sink`. end_of_stream when there is none.
  ReplayError control_step(ReplaySink& sink);
  /// The next vision group likewise.
  ReplayError vision_step(ReplaySink& sink);
  /// The host order: vision steps as soon as their control_before is reached, control steps
  /// otherwise, until both streams end (or `max_control` control steps, 0: all).
  ReplayError run_lockstep(ReplaySink& control_sink, ReplaySink& vision_sink, std::uint32_t max_control = 0);

  /// Monotonic counters read before and after each control / vision step (null: not timed);
  /// only steps recorded at or after `from_us` are counted in control_cost() / vision_cost().
  void set_step_clocks(std::uint64_t (*control_ticks)(), std::uint64_t (*vision_ticks)(), TimeUs from_us = 0) {
    control_ticks_ = control_ticks;
    vision_ticks_ = vision_ticks;
    cost_from_us_ = from_us;
  }
  const StepCost& control_cost() const { return control_cost_; }
  const StepCost& vision_cost() const { return vision_cost_; }

  /// The next vision group's control_before, or -1 when there is none.
  std::int64_t next_vision_due();
  std::uint32_t control_done() const { return control_done_.load(std::memory_order_acquire); }
  std::uint32_t vision_done() const { return vision_done_; }
  /// Steps whose replay did not match the recording (should be 0), and late vision steps.
  std::uint32_t mismatched_steps() const { return mismatched_.load(std::memory_order_relaxed); }
  std::uint32_t late_vision_steps() const { return late_; }
  const partitions::ControlPartition* control() const { return control_ ? &*control_ : nullptr; }
  const partitions::VisionPartition* vision() const { return vision_ ? &*vision_ : nullptr; }

 private:
  ReplayError emit(OutputRecord& out, ReplaySink& sink);
  void finish_step(ReplayHal& h, OutputRecord& out, bool late);

  const ReplaySetup& setup_;
  GroupStream& control_in_;
  GroupStream& vision_in_;
  std::uint8_t* control_buf_;
  std::size_t control_cap_;
  std::uint8_t* vision_buf_;
  std::size_t vision_cap_;
  OutputRecord control_out_;
  OutputRecord vision_out_;
  ReplayHal control_hal_;
  ReplayHal vision_hal_;
  partitions::Channels channels_{};
  std::optional<partitions::ControlPartition> control_;
  std::optional<partitions::VisionPartition> vision_;
  std::atomic<std::uint32_t> control_done_{0};
  std::atomic<std::uint32_t> mismatched_{0};
  std::uint32_t vision_done_ = 0;
  std::uint32_t late_ = 0;
  std::uint64_t (*control_ticks_)() = nullptr;
  std::uint64_t (*vision_ticks_)() = nullptr;
  TimeUs cost_from_us_ = 0;
  StepCost control_cost_{};
  StepCost vision_cost_{};
};

}  // namespace visforce::hal::replay
