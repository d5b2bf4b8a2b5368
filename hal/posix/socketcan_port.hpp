#pragma once
// SocketCAN backend: a PF_CAN raw socket bound to a kernel interface (can0, vcan0, ...), with
// acceptance filters (CAN_RAW_FILTER), error frames (CAN_RAW_ERR_FILTER: all classes), receive
// time stamps (SO_TIMESTAMP, moved from CLOCK_REALTIME to the monotonic HAL clock) and the kernel's
// dropped-frame counter (SO_RXQ_OVFL) as rx_overruns. The bus state follows the controller's
// error frames (warning, passive, bus-off, restarted).
//
// hal::CanFrame has the layout of `struct can_frame` (static_assert in the .cpp), so frames are
// read and written without translation.

#include <string>

#include "visforce/hal/can_port.hpp"

namespace visforce::hal::posix {

class SocketCanPort final : public CanPort {
 public:
  /// Opens `ifname`. Throws std::system_error naming the interface and the reason.
  explicit SocketCanPort(const std::string& ifname);
  ~SocketCanPort();
  SocketCanPort(const SocketCanPort&) = delete;
  SocketCanPort& operator=(const SocketCanPort&) = delete;

  HalStatus send(const CanFrame& frame, TimeUs deadline_us) override;
  HalStatus receive(CanFrame& out) override;
  HalStatus set_filters(const CanFilter* filters, std::size_t count) override;
  CanBusState state() const override { return state_; }
  CanStats stats() const override { return stats_; }

  bool wait_readable(TimeUs timeout_us);
  const std::string& interface_name() const { return ifname_; }

  /// True when the kernel offers PF_CAN raw sockets; otherwise `why` says what failed.
  static bool kernel_has_can(std::string* why);
  /// True when `ifname` exists and is a CAN interface.
  static bool interface_exists(const std::string& ifname, std::string* why);

 private:
  void note_error_frame(const CanFrame& f);

  std::string ifname_;
  int fd_ = -1;
  CanBusState state_ = CanBusState::error_active;
  CanStats stats_{};
  std::uint32_t kernel_drops_ = 0;
};

}  // namespace visforce::hal::posix
