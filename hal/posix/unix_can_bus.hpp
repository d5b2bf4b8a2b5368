#pragma once
// A userspace virtual CAN bus between processes, without kernel CAN support and without IP:
// every node binds a Unix-domain datagram socket in the bus's private directory, and sending a
// frame means one datagram to every other node's socket. Datagrams carry the frame in the
// `struct can_frame` layout (16 bytes) followed by its 8-byte bus time stamp (µs, CLOCK_MONOTONIC,
// shared by all processes of the machine) — exactly hal::CanFrame, 24 bytes.
//
//   directory  $XDG_RUNTIME_DIR/visforce-vcan/<bus>/ or /tmp/visforce-vcan-<uid>/<bus>/, mode 0700,
//              owned by the user (refused otherwise); sockets <pid>-<n>.sock, mode 0600
//   peers      the *.sock files of the directory, re-listed when it changes; a socket nobody is
//              bound to any more (a crashed node) is removed by the next sender
//   flow       a full receive queue at a peer makes the sender wait, up to the frame's deadline;
//              a peer that is still full then misses the frame (counted in tx_deadline_missed)
//   faults     receiver-side and seeded: drop, delay, corruption (a CRC error frame arrives
//              instead), and force_bus_off() for a while
//
// One thread uses a port at a time.

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "hal/posix/can_faults.hpp"
#include "hal/posix/fixed_ring.hpp"
#include "visforce/hal/can_port.hpp"

namespace visforce::hal::posix {

struct UnixCanOptions {
  std::string root;              ///< bus root directory; empty: default_root()
  std::uint64_t seed = 1;        ///< fault injection
  CanFaultConfig faults{};       ///< applied to frames this node receives
  std::size_t delay_capacity = 1024;  ///< frames held back by the delay fault
};

class UnixCanPort final : public CanPort {
 public:
  /// Joins bus `bus` (letters, digits, '-', '_', '.'; at most 32). Throws std::system_error or
  /// std::invalid_argument with a message that names the path and the reason.
  explicit UnixCanPort(const std::string& bus, UnixCanOptions options = {});
  ~UnixCanPort();
  UnixCanPort(const UnixCanPort&) = delete;
  UnixCanPort& operator=(const UnixCanPort&) = delete;

  HalStatus send(const CanFrame& frame, TimeUs deadline_us) override;
  HalStatus receive(CanFrame& out) override;
  HalStatus set_filters(const CanFilter* filters, std::size_t count) override;
  CanBusState state() const override;
  CanStats stats() const override { return stats_; }

  /// Waits until a frame may be received (or `timeout_us` passed). True when one is ready.
  bool wait_readable(TimeUs timeout_us);
  /// Other nodes on the bus now.
  std::size_t peer_count();
  /// This node goes bus-off now for `duration_us` (it neither sends nor receives).
  void force_bus_off(TimeUs duration_us);
  void set_faults(const CanFaultConfig& faults) { options_.faults = faults; }

  const std::string& bus() const { return bus_; }
  const std::string& socket_path() const { return path_; }
  const std::string& directory() const { return dir_; }

  /// $XDG_RUNTIME_DIR/visforce-vcan if that is set, else /tmp/visforce-vcan-<uid>.
  static std::string default_root();
  /// True for a usable bus name.
  static bool valid_bus_name(const std::string& bus);

 private:
  struct Peer {
    int fd = -1;
  };
  void refresh_peers(bool force);
  void drop_peer(const std::string& path, bool unlink_socket);
  void update_bus_off(TimeUs now);
  void push_local(const CanFrame& f);

  std::string bus_;
  UnixCanOptions options_;
  std::string dir_;
  std::string path_;
  int fd_ = -1;
  std::map<std::string, Peer> peers_;
  std::int64_t dir_mtime_ns_ = -1;
  TimeUs last_refresh_us_ = 0;
  std::vector<CanFilter> filters_;
  FaultRng rng_;
  struct Held {
    TimeUs due_us;
    CanFrame frame;
  };
  std::vector<Held> delayed_;  // sorted by due time
  FixedRing<CanFrame> local_;  // error frames this port generates for itself
  CanStats stats_{};
  bool bus_off_ = false;
  TimeUs bus_off_until_us_ = 0;
  TimeUs bus_off_ended_us_ = 0;  // frames sent before this were on the bus while we were off
};

}  // namespace visforce::hal::posix
