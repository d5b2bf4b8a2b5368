#pragma once
// CanPort: one node's view of a CAN bus. Implemented by the SocketCAN backend (hal/posix), the
// userspace virtual buses (hal/posix) and the STM32H743 FDCAN driver (hal/board/stm32h743).
//
// Contract:
//  - send() hands a frame to the controller. It returns ok once the frame is queued (or on the
//    wire); deadline_missed when it cannot be queued or leave before `deadline_us` (the frame is
//    then dropped, never sent late); bus_off while the controller is bus-off. A queued frame that
//    is still waiting when its deadline passes is cancelled and counted in tx_deadline_missed.
//  - receive() never blocks: ok with the oldest received frame (timestamp_us = time it was
//    received, on the clock of the HAL bundle), or empty. Error frames (kCanErrFlag) are
//    delivered like data frames when the backend can report bus errors.
//  - set_filters() keeps only frames with (frame.can_id & mask) == (id & mask) for at least one
//    filter (Linux CAN_RAW_FILTER semantics); an empty list accepts everything. Error frames
//    always pass.
//  - One thread (or one partition) uses a port at a time.

#include <cstddef>
#include <cstdint>

#include "core/types.hpp"
#include "visforce/hal/can_frame.hpp"
#include "visforce/hal/hal_status.hpp"

namespace visforce::hal {

enum class CanBusState : std::uint8_t {
  error_active = 0,  ///< normal operation
  error_warning,     ///< an error counter reached 96
  error_passive,     ///< an error counter reached 128
  bus_off,           ///< transmit error counter passed 255: the node is off the bus
  stopped,           ///< not started / closed
};

constexpr const char* to_string(CanBusState s) {
  switch (s) {
    case CanBusState::error_active: return "error_active";
    case CanBusState::error_warning: return "error_warning";
    case CanBusState::error_passive: return "error_passive";
    case CanBusState::bus_off: return "bus_off";
    case CanBusState::stopped: return "stopped";
  }
  return "unknown_can_bus_state";
}

struct CanStats {
  std::uint32_t tx_frames = 0;           ///< frames sent
  std::uint32_t rx_frames = 0;           ///< frames received (data and remote; not error frames)
  std::uint32_t tx_deadline_missed = 0;  ///< frames dropped because their deadline passed
  std::uint32_t rx_overruns = 0;         ///< frames lost because the receive queue was full
  std::uint32_t error_frames = 0;        ///< error frames received (controller reports)
  std::uint32_t bus_errors = 0;          ///< protocol, CRC, ACK errors counted on this node
  std::uint32_t bus_off_events = 0;      ///< transitions into bus-off
  std::uint8_t tx_error_counter = 0;     ///< TEC (ISO 11898-1 fault confinement)
  std::uint8_t rx_error_counter = 0;     ///< REC
};

struct CanFilter {
  std::uint32_t id = 0;    ///< can_id to match (with kCanEffFlag for extended ids)
  std::uint32_t mask = 0;  ///< bits of can_id that must match
};

/// Linux CAN_RAW_FILTER matching of one frame against a filter list (empty list: accept).
constexpr bool filter_accepts(const CanFilter* filters, std::size_t count, const CanFrame& f) {
  if (count == 0 || f.is_error()) return true;
  for (std::size_t i = 0; i < count; ++i) {
    if ((f.can_id & filters[i].mask) == (filters[i].id & filters[i].mask)) return true;
  }
  return false;
}

/// Filter that accepts the standard data frames whose id matches `id` under `mask` (11 bits).
constexpr CanFilter std_filter(std::uint32_t id, std::uint32_t mask) {
  return CanFilter{id & kCanSffMask, (mask & kCanSffMask) | kCanEffFlag | kCanRtrFlag};
}

class CanPort {
 public:
  virtual HalStatus send(const CanFrame& frame, TimeUs deadline_us) = 0;
  virtual HalStatus receive(CanFrame& out) = 0;
  virtual HalStatus set_filters(const CanFilter* filters, std::size_t count) = 0;
  virtual CanBusState state() const = 0;
  virtual CanStats stats() const = 0;

 protected:
  ~CanPort() = default;
};

}  // namespace visforce::hal
