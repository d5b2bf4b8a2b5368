#pragma once
// The recorded-I/O format of processor-in-the-loop and the recorded timing tests
// (docs/timing.md, "Processor in the loop"). Everything a partition asked its HAL bundle during
// an emulator run is written, call by call, so that a replay (hal/replay/replay_hal.hpp) can
// answer the same questions with the same answers, on the host or on the board, and capture
// what the partition did with them.
//
// A recording is a folder of five little-endian files:
//
//   setup.bin        SetupHeader, then the raw bytes of the FirmwareConfig (up to its program
//                    pointer, then its frame_origin table), the DeviceConfig, the tff::Program
//                    and the skills::SkillParameters. The header carries their sizes and a few
//                    offsets; a replay built with another layout refuses the file.
//   control.bin      one group per control step, the first (index 0) for the calls made while
//   vision.bin       the partition was constructed: GroupHeader (32 bytes), then `calls` call
//                    records of `bytes` bytes: an Op byte and its payload (the table below).
//   control_out.bin  OutputHeader and the field names, then one OutputRecord per group: what
//   vision_out.bin   the partition sent to its HAL and published (out_fields.hpp).
//
// Call payloads (inputs: what the HAL returned; outputs: what the partition passed):
//
//   clock_now          i64 now_us
//   can_send           frame (24), i64 deadline_us, u8 status
//   can_receive        u8 status, frame (24) when ok
//   can_set_filters    u32 count, count × (u32 id, u32 mask), u8 status
//   can_state          u8 state
//   can_stats          7 × u32, u8 TEC, u8 REC
//   analog_write       6 × f64 volts, u8 status
//   analog_max         f64 volts
//   encoders_read      u8 status, 6 × i32 ticks, i64 stamp_us
//   dio_write          u8 drive_enable_mask, u8 brake_release_mask, u8 status
//   dio_read           u8 status, u8 emergency_stop, u8 drive_fault_mask
//   watchdog_kick      i64 now_us
//   watchdog_expired   i64 now_us, u8 expired
//   watchdog_timeout   i64 timeout_us
//   frame_acquire,     u8 status; when ok: u16 width, u16 height, u32 stride, i64 exposure_us,
//   frame_acquire_save u32 sequence, u8 buffer, width × height pixel bytes (rows packed)
//   frame_release      u8 save, u8 handed_to_saver
//   frame_finish_save  (nothing)
//   frame_stats        5 × u32
//
// A frame is 16 bytes of Linux `struct can_frame` (can_frame.hpp) and the i64 time stamp.

#include <cstddef>
#include <cstdint>
#include <cstring>

#include "visforce/hal/can_port.hpp"
#include "visforce/hal/encoder_in.hpp"
#include "visforce/hal/frame_grabber.hpp"

static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__, "the recorded-I/O codec assumes a little-endian CPU");

namespace visforce::hal::replay {

inline constexpr std::uint32_t kFormatVersion = 1;
inline constexpr char kSetupMagic[8] = {'V', 'F', 'P', 'I', 'L', 'S', 'U', '1'};
inline constexpr char kOutputMagic[8] = {'V', 'F', 'P', 'I', 'L', 'O', 'U', '1'};
inline constexpr std::uint32_t kGroupMagic = 0x50524756u;   ///< "VGRP" on the wire
inline constexpr std::uint32_t kRecordMagic = 0x43455256u;  ///< "VREC" on the wire

/// One HAL call.
enum class Op : std::uint8_t {
  clock_now = 1,
  can_send,
  can_receive,
  can_set_filters,
  can_state,
  can_stats,
  analog_write,
  analog_max,
  encoders_read,
  dio_write,
  dio_read,
  watchdog_kick,
  watchdog_expired,
  watchdog_timeout,
  frame_acquire,
  frame_release,
  frame_acquire_save,
  frame_finish_save,
  frame_stats,
};
const char* to_string(Op op);

/// The header of one group (32 bytes on the wire, in this order).
struct GroupHeader {
  std::uint32_t magic = kGroupMagic;
  std::uint32_t index = 0;           ///< 0: construction; 1, 2, ...: steps
  std::int64_t t_us = 0;             ///< the `now` the step was called with (0 for index 0)
  std::uint32_t control_before = 0;  ///< control steps completed before this step began
  std::uint32_t bytes = 0;           ///< payload bytes that follow
  std::uint32_t calls = 0;           ///< call records in the payload
  std::uint32_t reserved = 0;
};
inline constexpr std::size_t kGroupHeaderBytes = 32;

/// setup.bin: the run and the layout of the configuration blobs that follow it.
struct SetupHeader {
  char magic[8] = {};
  std::uint32_t version = kFormatVersion;
  std::uint32_t header_bytes = 0;       ///< bytes of this header on the wire (kSetupHeaderBytes)
  std::uint32_t control_period_us = 0;
  std::uint32_t vision_period_us = 0;
  std::uint32_t control_steps = 0;      ///< groups in control.bin after the construction group
  std::uint32_t vision_steps = 0;
  std::uint32_t max_control_group = 0;  ///< largest group payload (bytes), for the replay's buffers
  std::uint32_t max_vision_group = 0;
  // Layout of the blobs (a replay compares these with its own).
  std::uint32_t config_prefix_bytes = 0;  ///< offsetof(FirmwareConfig, program)
  std::uint32_t frame_origin_bytes = 0;   ///< sizeof(FirmwareConfig::frame_origin)
  std::uint32_t device_config_bytes = 0;
  std::uint32_t program_bytes = 0;
  std::uint32_t skill_parameters_bytes = 0;
  std::uint32_t config_camera_offset = 0;   ///< offsetof(FirmwareConfig, camera)
  std::uint32_t config_vision_offset = 0;   ///< offsetof(FirmwareConfig, vision)
  std::uint32_t config_control_offset = 0;  ///< offsetof(FirmwareConfig, control)
  std::uint32_t pose_bytes = 0;             ///< sizeof(Pose)
  char scenario[64] = {};                   ///< scenario name, NUL-terminated
};
inline constexpr std::size_t kSetupHeaderBytes = 8 + 17 * 4 + 64;

// ---- byte codec over caller-owned buffers ----

class ByteWriter {
 public:
  ByteWriter(std::uint8_t* data, std::size_t capacity) : data_(data), cap_(capacity) {}
  void bytes(const void* p, std::size_t n) {
    if (n > cap_ - pos_ || overflow_) {
      overflow_ = true;
      return;
    }
    std::memcpy(data_ + pos_, p, n);
    pos_ += n;
  }
  void u8(std::uint8_t v) { bytes(&v, 1); }
  void u16(std::uint16_t v) { bytes(&v, 2); }
  void u32(std::uint32_t v) { bytes(&v, 4); }
  void i32(std::int32_t v) { bytes(&v, 4); }
  void i64(std::int64_t v) { bytes(&v, 8); }
  void f64(double v) { bytes(&v, 8); }
  std::size_t size() const { return pos_; }
  bool overflow() const { return overflow_; }
  std::uint8_t* data() const { return data_; }
  /// Overwrites 4 bytes at `at` (a count or size filled in afterwards).
  void patch_u32(std::size_t at, std::uint32_t v) {
    if (at + 4 <= pos_) std::memcpy(data_ + at, &v, 4);
  }

 private:
  std::uint8_t* data_;
  std::size_t cap_;
  std::size_t pos_ = 0;
  bool overflow_ = false;
};

class ByteReader {
 public:
  ByteReader() = default;
  ByteReader(const std::uint8_t* data, std::size_t size) : data_(data), size_(size) {}
  bool bytes(void* p, std::size_t n) {
    if (n > size_ - pos_ || underflow_) {
      underflow_ = true;
      if (n > 0) std::memset(p, 0, n);
      return false;
    }
    std::memcpy(p, data_ + pos_, n);
    pos_ += n;
    return true;
  }
  /// A pointer to the next `n` bytes, skipped (null when fewer remain).
  const std::uint8_t* view(std::size_t n) {
    if (n > size_ - pos_ || underflow_) {
      underflow_ = true;
      return nullptr;
    }
    const std::uint8_t* p = data_ + pos_;
    pos_ += n;
    return p;
  }
  std::uint8_t u8() { return get<std::uint8_t>(); }
  std::uint16_t u16() { return get<std::uint16_t>(); }
  std::uint32_t u32() { return get<std::uint32_t>(); }
  std::int32_t i32() { return get<std::int32_t>(); }
  std::int64_t i64() { return get<std::int64_t>(); }
  double f64() { return get<double>(); }
  /// The next byte without consuming it (0 at the end).
  std::uint8_t peek() const { return pos_ < size_ ? data_[pos_] : 0u; }
  bool at_end() const { return pos_ >= size_; }
  bool underflow() const { return underflow_; }
  std::size_t position() const { return pos_; }

 private:
  template <class T>
  T get() {
    T v{};
    bytes(&v, sizeof v);
    return v;
  }
  const std::uint8_t* data_ = nullptr;
  std::size_t size_ = 0;
  std::size_t pos_ = 0;
  bool underflow_ = false;
};

// ---- codecs of the HAL structures ----

void put_frame(ByteWriter& w, const CanFrame& f);
CanFrame get_frame(ByteReader& r);
void put_can_stats(ByteWriter& w, const CanStats& s);
CanStats get_can_stats(ByteReader& r);
void put_encoder_sample(ByteWriter& w, const EncoderSample& s);
EncoderSample get_encoder_sample(ByteReader& r);
void put_grabber_stats(ByteWriter& w, const FrameGrabberStats& s);
FrameGrabberStats get_grabber_stats(ByteReader& r);
/// A frame view's metadata and its pixels, rows packed (width bytes each).
void put_frame_view(ByteWriter& w, const FrameView& v);
/// Reads what put_frame_view wrote; the pixels stay in the reader's buffer (stride = width).
FrameView get_frame_view(ByteReader& r);

void put_group_header(ByteWriter& w, const GroupHeader& h);
GroupHeader get_group_header(ByteReader& r);
void put_setup_header(ByteWriter& w, const SetupHeader& h);
SetupHeader get_setup_header(ByteReader& r);

}  // namespace visforce::hal::replay
