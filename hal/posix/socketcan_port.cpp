#include "hal/posix/socketcan_port.hpp"

#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstddef>
#include <cstring>
#include <system_error>
#include <vector>

#include "hal/posix/posix_clock.hpp"
#include "hal/posix/throw_errno.hpp"

namespace visforce::hal::posix {

// The HAL frame is `struct can_frame` plus a time stamp: SocketCAN and the virtual buses move it
// as it is.
static_assert(sizeof(can_frame) == kCanFrameWireSize);
static_assert(offsetof(can_frame, can_id) == offsetof(CanFrame, can_id));
static_assert(offsetof(can_frame, can_dlc) == offsetof(CanFrame, len));
static_assert(offsetof(can_frame, data) == offsetof(CanFrame, data));
static_assert(alignof(can_frame) <= alignof(CanFrame));
static_assert(CAN_EFF_FLAG == kCanEffFlag && CAN_RTR_FLAG == kCanRtrFlag && CAN_ERR_FLAG == kCanErrFlag);
static_assert(CAN_SFF_MASK == kCanSffMask && CAN_EFF_MASK == kCanEffMask && CAN_ERR_MASK == kCanErrMask);
static_assert(CAN_ERR_TX_TIMEOUT == kCanErrTxTimeout && CAN_ERR_LOSTARB == kCanErrLostArb);
static_assert(CAN_ERR_CRTL == kCanErrCrtl && CAN_ERR_PROT == kCanErrProt && CAN_ERR_TRX == kCanErrTrx);
static_assert(CAN_ERR_ACK == kCanErrAck && CAN_ERR_BUSOFF == kCanErrBusOff);
static_assert(CAN_ERR_BUSERROR == kCanErrBusError && CAN_ERR_RESTARTED == kCanErrRestarted);
static_assert(CAN_ERR_CRTL_RX_OVERFLOW == kCanErrCrtlRxOverflow && CAN_ERR_CRTL_TX_OVERFLOW == kCanErrCrtlTxOverflow);
static_assert(CAN_ERR_CRTL_RX_WARNING == kCanErrCrtlRxWarning && CAN_ERR_CRTL_TX_WARNING == kCanErrCrtlTxWarning);
static_assert(CAN_ERR_CRTL_RX_PASSIVE == kCanErrCrtlRxPassive && CAN_ERR_CRTL_TX_PASSIVE == kCanErrCrtlTxPassive);
static_assert(CAN_ERR_CRTL_ACTIVE == kCanErrCrtlActive);
static_assert(CAN_ERR_PROT_FORM == kCanErrProtForm && CAN_ERR_PROT_STUFF == kCanErrProtStuff);
static_assert(CAN_ERR_PROT_LOC_CRC_SEQ == kCanErrProtLocCrcSeq);

bool SocketCanPort::kernel_has_can(std::string* why) {
  const int fd = ::socket(PF_CAN, SOCK_RAW | SOCK_CLOEXEC, CAN_RAW);
  if (fd < 0) {
    if (why) *why = std::string("socket(PF_CAN, SOCK_RAW, CAN_RAW) failed: ") + std::strerror(errno);
    return false;
  }
  ::close(fd);
  return true;
}

bool SocketCanPort::interface_exists(const std::string& ifname, std::string* why) {
  if (!kernel_has_can(why)) return false;
  if (::if_nametoindex(ifname.c_str()) == 0) {
    if (why) *why = "no network interface named " + ifname;
    return false;
  }
  return true;
}

SocketCanPort::SocketCanPort(const std::string& ifname) : ifname_(ifname) {
  if (ifname.empty() || ifname.size() >= IFNAMSIZ) throw std::invalid_argument("bad CAN interface name '" + ifname + "'");
  fd_ = ::socket(PF_CAN, SOCK_RAW | SOCK_CLOEXEC | SOCK_NONBLOCK, CAN_RAW);
  if (fd_ < 0) throw_errno("socket(PF_CAN) for " + ifname + " (does the kernel have CAN support?)");
  const unsigned index = ::if_nametoindex(ifname.c_str());
  if (index == 0) {
    ::close(fd_);
    throw std::system_error(ENODEV, std::generic_category(), "no CAN interface " + ifname);
  }
  const can_err_mask_t err_mask = CAN_ERR_MASK;
  ::setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &err_mask, sizeof err_mask);
  const int on = 1;
  ::setsockopt(fd_, SOL_SOCKET, SO_TIMESTAMP, &on, sizeof on);
  ::setsockopt(fd_, SOL_SOCKET, SO_RXQ_OVFL, &on, sizeof on);
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = static_cast<int>(index);
  if (::bind(fd_, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0) {
    const int e = errno;
    ::close(fd_);
    errno = e;
    throw_errno("cannot bind to CAN interface " + ifname);
  }
}

SocketCanPort::~SocketCanPort() {
  if (fd_ >= 0) ::close(fd_);
}

HalStatus SocketCanPort::set_filters(const CanFilter* filters, std::size_t count) {
  std::vector<can_filter> k(count);
  for (std::size_t i = 0; i < count; ++i) {
    k[i].can_id = filters[i].id;
    k[i].can_mask = filters[i].mask;
  }
  // An empty list means "accept everything": one filter with mask 0.
  if (count == 0) k.push_back(can_filter{0, 0});
  if (::setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_FILTER, k.data(), static_cast<socklen_t>(k.size() * sizeof(can_filter))) != 0) {
    return HalStatus::io_error;
  }
  return HalStatus::ok;
}

HalStatus SocketCanPort::send(const CanFrame& frame, TimeUs deadline_us) {
  if (!is_valid_frame(frame)) return HalStatus::invalid_argument;
  if (state_ == CanBusState::bus_off) return HalStatus::bus_off;
  for (;;) {
    const ssize_t n = ::write(fd_, &frame, kCanFrameWireSize);
    if (n == static_cast<ssize_t>(kCanFrameWireSize)) {
      ++stats_.tx_frames;
      return HalStatus::ok;
    }
    if (n < 0 && errno == EINTR) continue;
    if (n < 0 && (errno == ENOBUFS || errno == EAGAIN)) {
      const TimeUs left = deadline_us - monotonic_now_us();
      if (left <= 0) {
        ++stats_.tx_deadline_missed;
        return HalStatus::deadline_missed;
      }
      pollfd p{fd_, POLLOUT, 0};
      ::poll(&p, 1, static_cast<int>(std::min<TimeUs>((left + 999) / 1000, 1000)));
      continue;
    }
    if (n < 0 && errno == ENETDOWN) return HalStatus::not_ready;
    return HalStatus::io_error;
  }
}

void SocketCanPort::note_error_frame(const CanFrame& f) {
  ++stats_.error_frames;
  const std::uint32_t cls = f.can_id & kCanErrMask;
  if ((cls & (kCanErrProt | kCanErrBusError | kCanErrAck)) != 0u) ++stats_.bus_errors;
  if ((cls & kCanErrBusOff) != 0u) {
    if (state_ != CanBusState::bus_off) ++stats_.bus_off_events;
    state_ = CanBusState::bus_off;
  } else if ((cls & kCanErrRestarted) != 0u) {
    state_ = CanBusState::error_active;
  } else if ((cls & kCanErrCrtl) != 0u) {
    const std::uint8_t s = f.data[1];
    if ((s & (kCanErrCrtlRxPassive | kCanErrCrtlTxPassive)) != 0u) {
      state_ = CanBusState::error_passive;
    } else if ((s & (kCanErrCrtlRxWarning | kCanErrCrtlTxWarning)) != 0u) {
      state_ = CanBusState::error_warning;
    } else if ((s & kCanErrCrtlActive) != 0u) {
      state_ = CanBusState::error_active;
    }
    if ((s & kCanErrCrtlRxOverflow) != 0u) ++stats_.rx_overruns;
  }
  if ((cls & kCanErrCnt) != 0u) {
    stats_.tx_error_counter = f.data[6];
    stats_.rx_error_counter = f.data[7];
  }
}

HalStatus SocketCanPort::receive(CanFrame& out) {
  for (;;) {
    CanFrame f;
    iovec iov{&f, kCanFrameWireSize};
    alignas(cmsghdr) char control[CMSG_SPACE(sizeof(timeval)) + CMSG_SPACE(sizeof(std::uint32_t))];
    msghdr msg{};
    msg.msg_iov = &iov;
    msg.msg_iovlen = 1;
    msg.msg_control = control;
    msg.msg_controllen = sizeof control;
    const ssize_t n = ::recvmsg(fd_, &msg, MSG_DONTWAIT);
    if (n < 0) {
      if (errno == EINTR) continue;
      return errno == EAGAIN || errno == EWOULDBLOCK ? HalStatus::empty : HalStatus::io_error;
    }
    if (n != static_cast<ssize_t>(kCanFrameWireSize)) continue;  // CAN FD frames are not ours
    // SO_TIMESTAMP is CLOCK_REALTIME: move it onto the monotonic HAL clock.
    TimeUs stamp = monotonic_now_us();
    for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c != nullptr; c = CMSG_NXTHDR(&msg, c)) {
      if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SO_TIMESTAMP) {
        timeval tv{};
        std::memcpy(&tv, CMSG_DATA(c), sizeof tv);
        const TimeUs rt = static_cast<TimeUs>(tv.tv_sec) * 1'000'000 + tv.tv_usec;
        stamp = rt - (realtime_now_us() - monotonic_now_us());
      } else if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SO_RXQ_OVFL) {
        std::uint32_t drops = 0;
        std::memcpy(&drops, CMSG_DATA(c), sizeof drops);
        if (drops > kernel_drops_) stats_.rx_overruns += drops - kernel_drops_;
        kernel_drops_ = drops;
      }
    }
    f.timestamp_us = stamp;
    if (f.is_error()) {
      note_error_frame(f);
    } else {
      ++stats_.rx_frames;
    }
    out = f;
    return HalStatus::ok;
  }
}

bool SocketCanPort::wait_readable(TimeUs timeout_us) {
  pollfd p{fd_, POLLIN, 0};
  return ::poll(&p, 1, static_cast<int>(std::max<TimeUs>(0, (timeout_us + 999) / 1000))) > 0;
}

}  // namespace visforce::hal::posix
