#pragma once
// A classic CAN frame as the HAL moves it. The first 16 bytes have exactly the layout of Linux's
// `struct can_frame` (can_id with the EFF/RTR/ERR flags in bits 31/30/29, len 0..8, three pad
// bytes, data[8] 8-byte aligned), so SocketCAN and the virtual buses copy frames without
// translation; the POSIX backend static_asserts this against <linux/can.h>. A receive time stamp
// (µs of the monotonic HAL clock) follows.
//
// The flag and error-class constants below are the values of <linux/can.h> and
// <linux/can/error.h>, repeated here because firmware headers include no OS header.

#include <cstddef>
#include <cstdint>
#include <initializer_list>

namespace visforce::hal {

constexpr std::uint32_t kCanEffFlag = 0x80000000u;  ///< extended (29-bit) identifier
constexpr std::uint32_t kCanRtrFlag = 0x40000000u;  ///< remote transmission request
constexpr std::uint32_t kCanErrFlag = 0x20000000u;  ///< error frame (controller report)
constexpr std::uint32_t kCanSffMask = 0x000007FFu;
constexpr std::uint32_t kCanEffMask = 0x1FFFFFFFu;
constexpr std::uint32_t kCanErrMask = 0x1FFFFFFFu;
constexpr std::uint8_t kCanMaxLen = 8;

// Error classes in the can_id of an error frame (linux/can/error.h), data length 8.
constexpr std::uint32_t kCanErrTxTimeout = 0x001;
constexpr std::uint32_t kCanErrLostArb = 0x002;
constexpr std::uint32_t kCanErrCrtl = 0x004;      ///< controller problem, details in data[1]
constexpr std::uint32_t kCanErrProt = 0x008;      ///< protocol violation, data[2] type, data[3] location
constexpr std::uint32_t kCanErrTrx = 0x010;
constexpr std::uint32_t kCanErrAck = 0x020;
constexpr std::uint32_t kCanErrBusOff = 0x040;
constexpr std::uint32_t kCanErrBusError = 0x080;
constexpr std::uint32_t kCanErrRestarted = 0x100;
constexpr std::uint32_t kCanErrCnt = 0x200;       ///< data[6] = TEC, data[7] = REC are valid
// data[1] of a kCanErrCrtl frame
constexpr std::uint8_t kCanErrCrtlRxOverflow = 0x01;
constexpr std::uint8_t kCanErrCrtlTxOverflow = 0x02;
constexpr std::uint8_t kCanErrCrtlRxWarning = 0x04;
constexpr std::uint8_t kCanErrCrtlTxWarning = 0x08;
constexpr std::uint8_t kCanErrCrtlRxPassive = 0x10;
constexpr std::uint8_t kCanErrCrtlTxPassive = 0x20;
constexpr std::uint8_t kCanErrCrtlActive = 0x40;
// data[2] (type) and data[3] (location) of a kCanErrProt frame
constexpr std::uint8_t kCanErrProtForm = 0x02;
constexpr std::uint8_t kCanErrProtStuff = 0x04;
constexpr std::uint8_t kCanErrProtLocCrcSeq = 0x08;

struct CanFrame {
  std::uint32_t can_id = 0;  ///< identifier plus kCanEffFlag / kCanRtrFlag / kCanErrFlag
  std::uint8_t len = 0;      ///< payload length 0..8 (for RTR frames: the requested length)
  std::uint8_t pad = 0;
  std::uint8_t res0 = 0;
  std::uint8_t len8_dlc = 0;  ///< unused by visforce (Linux: raw DLC 9..15), always 0
  alignas(8) std::uint8_t data[kCanMaxLen] = {};
  std::int64_t timestamp_us = 0;  ///< receive time (µs, monotonic HAL clock); 0 on send

  constexpr bool is_extended() const { return (can_id & kCanEffFlag) != 0u; }
  constexpr bool is_rtr() const { return (can_id & kCanRtrFlag) != 0u; }
  constexpr bool is_error() const { return (can_id & kCanErrFlag) != 0u; }
  /// The 11- or 29-bit identifier (or the error class bits of an error frame).
  constexpr std::uint32_t id() const {
    if (is_error()) return can_id & kCanErrMask;
    return is_extended() ? (can_id & kCanEffMask) : (can_id & kCanSffMask);
  }
};

static_assert(offsetof(CanFrame, can_id) == 0);
static_assert(offsetof(CanFrame, len) == 4);
static_assert(offsetof(CanFrame, data) == 8);
static_assert(offsetof(CanFrame, timestamp_us) == 16);
static_assert(sizeof(CanFrame) == 24);

/// Size of the Linux-compatible prefix (`struct can_frame`, CAN_MTU).
constexpr std::size_t kCanFrameWireSize = 16;

/// A standard-identifier data frame (id masked to 11 bits, len clamped to 8).
constexpr CanFrame make_std_frame(std::uint32_t id, const std::uint8_t* data, std::uint8_t len) {
  CanFrame f;
  f.can_id = id & kCanSffMask;
  f.len = len > kCanMaxLen ? kCanMaxLen : len;
  for (std::uint8_t i = 0; i < f.len; ++i) f.data[i] = data[i];
  return f;
}

/// An extended-identifier data frame (id masked to 29 bits, len clamped to 8).
constexpr CanFrame make_ext_frame(std::uint32_t id, const std::uint8_t* data, std::uint8_t len) {
  CanFrame f = make_std_frame(0, data, len);
  f.can_id = (id & kCanEffMask) | kCanEffFlag;
  return f;
}

/// A frame with `can_id` taken as it is (flags included) and the given bytes (at most 8 kept).
constexpr CanFrame make_frame(std::uint32_t can_id, std::initializer_list<std::uint8_t> bytes) {
  CanFrame f;
  f.can_id = can_id;
  for (std::uint8_t b : bytes) {
    if (f.len == kCanMaxLen) break;
    f.data[f.len++] = b;
  }
  return f;
}

/// True when the frame is valid to send: len ≤ 8, no stray bits above an 11-bit standard id.
constexpr bool is_valid_frame(const CanFrame& f) {
  if (f.len > kCanMaxLen) return false;
  if (f.is_error()) return true;
  if (!f.is_extended() && (f.can_id & ~(kCanSffMask | kCanRtrFlag)) != 0u) return false;
  return true;
}

/// Payload equality of two frames (id with flags, length and the `len` data bytes).
constexpr bool same_frame(const CanFrame& a, const CanFrame& b) {
  if (a.can_id != b.can_id || a.len != b.len) return false;
  if (a.is_rtr()) return true;
  for (std::uint8_t i = 0; i < a.len && i < kCanMaxLen; ++i) {
    if (a.data[i] != b.data[i]) return false;
  }
  return true;
}

}  // namespace visforce::hal
