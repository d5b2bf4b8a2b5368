#pragma once
// The status every HAL interface call returns: a small enum with readable names, so a caller
// can log or count failures without knowing the backend (SocketCAN, virtual bus, board driver).

#include <cstdint>

namespace visforce::hal {

enum class HalStatus : std::uint8_t {
  ok = 0,
  empty,             ///< nothing to receive (non-blocking receive)
  deadline_missed,   ///< the operation could not complete before its deadline
  bus_off,           ///< the CAN controller is bus-off: nothing is sent or received
  invalid_argument,  ///< a frame, channel or value outside the interface's domain
  not_ready,         ///< the device is not initialised or not started
  io_error,          ///< the backend reported a failure (errno, a bus fault, a NACK)
};

/// Readable name of a HalStatus ("deadline_missed", ...). Never returns null.
constexpr const char* to_string(HalStatus s) {
  switch (s) {
    case HalStatus::ok: return "ok";
    case HalStatus::empty: return "empty";
    case HalStatus::deadline_missed: return "deadline_missed";
    case HalStatus::bus_off: return "bus_off";
    case HalStatus::invalid_argument: return "invalid_argument";
    case HalStatus::not_ready: return "not_ready";
    case HalStatus::io_error: return "io_error";
  }
  return "unknown_hal_status";
}

}  // namespace visforce::hal
