#pragma once
// InProcessCanBus: a deterministic CAN bus inside one process, for the lockstep emulator and for
// tests. Nothing happens on its own: time moves only with advance_to(), so a run is repeatable to
// the microsecond and needs no threads.
//
// Model:
//  - One frame on the wire at a time; a frame takes its nominal bit count at the configured bit
//    rate (47 + 8·len bits for an 11-bit id, 67 + 8·len for a 29-bit id, stuff bits ignored, the
//    3-bit intermission included). Among the frames waiting when the wire goes idle, the lowest
//    arbitration field wins (standard before extended with the same base id, data before remote).
//  - Each node's transmit queue is FIFO. A frame still queued at its deadline is dropped and
//    counted (tx_deadline_missed).
//  - Receivers get a frame `latency_us` after its last bit, stamped with that delivery time; the
//    sender does not receive its own frames. Receive queues are bounded (rx_overruns).
//  - Fault confinement as in ISO 11898-1, simplified: a corrupted frame raises the sender's
//    transmit error counter by 8 and each receiver's receive counter by 1; a good frame lowers
//    them by 1. Warning at 96, passive at 128, bus-off above 255. State changes are reported to
//    the node as Linux-style error frames.
//  - Fault injection (CanFaultConfig) draws from a seeded FaultRng: drop, delay, corrupt; and
//    force_bus_off() takes a node off the bus for a while. The emulator's fault injection adds
//    windowed rules (CanFaultRule: drop, burst, delay, corrupt, wrong id; a second seeded
//    generator, so that rules do not change the draws of CanFaultConfig) and bus-offs at a given
//    time (schedule_bus_off).
//
// Not thread-safe: one thread drives the bus and all its nodes.

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "hal/posix/can_faults.hpp"
#include "hal/posix/fixed_ring.hpp"
#include "visforce/hal/can_port.hpp"

namespace visforce::hal::posix {

class InProcessCanBus {
 public:
  struct Config {
    std::uint32_t bitrate = 1'000'000;
    TimeUs latency_us = 0;           ///< extra delay between the last bit and the receiver
    std::size_t rx_capacity = 256;   ///< frames per node receive queue
    std::size_t tx_capacity = 64;    ///< frames per node transmit queue
    std::uint64_t seed = 1;          ///< fault injection
    CanFaultConfig faults{};
    TimeUs bus_off_recovery_us = 0;  ///< automatic restart after bus-off; 0: stay off until restart()
  };

  class Node final : public CanPort {
   public:
    HalStatus send(const CanFrame& frame, TimeUs deadline_us) override;
    HalStatus receive(CanFrame& out) override;
    HalStatus set_filters(const CanFilter* filters, std::size_t count) override;
    CanBusState state() const override;
    CanStats stats() const override { return stats_; }

    const std::string& name() const { return name_; }
    std::size_t pending_rx() const { return rx_.size(); }
    std::size_t pending_tx() const { return tx_.size(); }

   private:
    friend class InProcessCanBus;
    struct Queued {
      CanFrame frame;
      TimeUs enqueued_us;
      TimeUs deadline_us;
    };
    Node(InProcessCanBus& bus, std::string name)
        : bus_(bus), name_(std::move(name)), tx_(bus.config_.tx_capacity), rx_(bus.config_.rx_capacity) {}
    void deliver(const CanFrame& f);
    void set_counters(int tec, int rec, TimeUs t_us);

    InProcessCanBus& bus_;
    std::string name_;
    FixedRing<Queued> tx_;
    FixedRing<CanFrame> rx_;
    std::vector<CanFilter> filters_;
    CanStats stats_{};
    int tec_ = 0;
    int rec_ = 0;
    bool bus_off_ = false;
    TimeUs restart_at_us_ = 0;  // 0: manual restart
  };

  using Tap = std::function<void(const CanFrame& frame, const Node& sender)>;

  explicit InProcessCanBus(Config config);
  InProcessCanBus(const InProcessCanBus&) = delete;
  InProcessCanBus& operator=(const InProcessCanBus&) = delete;

  /// Adds a node; the reference stays valid for the bus's lifetime.
  Node& attach(std::string name);
  /// The node attached under `name` (the first, when several share it), or nullptr.
  Node* find_node(const std::string& name);

  /// Runs the bus up to time `t_us`: transmissions, deliveries, recoveries. Never goes back.
  void advance_to(TimeUs t_us);
  TimeUs now_us() const { return now_; }
  /// When something next happens on its own (a delivery, a transmission start, a recovery).
  std::optional<TimeUs> next_event_us() const;

  void set_faults(const CanFaultConfig& faults) { config_.faults = faults; }
  const Config& config() const { return config_; }
  /// Takes `node` off the bus now (bus-off); it restarts after `duration_us` (0: restart() only).
  void force_bus_off(Node& node, TimeUs duration_us);
  /// Manual recovery from bus-off (Linux: `ip link set canX type can restart`).
  void restart(Node& node);
  /// Takes `node` off the bus at `at_us` (as force_bus_off then) for `duration_us` (0: until
  /// restart()). Counted in bus_offs_injected().
  void schedule_bus_off(Node& node, TimeUs at_us, TimeUs duration_us);
  std::uint64_t bus_offs_injected() const { return bus_offs_injected_; }

  /// Adds a windowed fault rule (can_faults.hpp); returns its index.
  std::size_t add_fault_rule(const CanFaultRule& rule);
  const CanFaultRule& fault_rule(std::size_t index) const { return rules_.at(index); }
  std::size_t fault_rule_count() const { return rules_.size(); }

  /// Called for every frame that completed on the wire (and every error frame the bus generates
  /// for a corrupted frame), in wire order, stamped with its end-of-frame time.
  void set_tap(Tap tap) { tap_ = std::move(tap); }
  std::uint64_t frames_on_wire() const { return frames_on_wire_; }

  /// Bits of a frame on the wire (without stuff bits, with the intermission).
  static std::uint32_t frame_bits(const CanFrame& f);
  /// The arbitration field as a number: the lower value wins arbitration.
  static std::uint32_t arbitration_key(const CanFrame& f);

 private:
  struct Delivery {
    CanFrame frame;
    const Node* sender;  // nullptr: deliver to `target` only
    Node* target;
  };

  void transmit_until(TimeUs t_us);
  void deliver_until(TimeUs t_us);
  void recover_until(TimeUs t_us);
  void schedule(TimeUs at_us, const CanFrame& f, const Node* sender, Node* target);
  void go_bus_off(Node& n, TimeUs t_us, TimeUs duration_us);
  void scheduled_bus_offs_until(TimeUs t_us);
  FrameFate rule_fate(CanFrame& f, const Node& sender, TimeUs start_us, TimeUs& extra_delay_us);

  struct ScheduledBusOff {
    Node* node;
    TimeUs at_us;
    TimeUs duration_us;
    bool done;
  };

  Config config_;
  std::vector<std::unique_ptr<Node>> nodes_;
  std::multimap<TimeUs, Delivery> deliveries_;  // multimap keeps insertion order for equal times
  FaultRng rng_;
  FaultRng rule_rng_;
  std::vector<CanFaultRule> rules_;
  std::vector<ScheduledBusOff> bus_offs_;
  std::uint64_t bus_offs_injected_ = 0;
  Tap tap_;
  TimeUs now_ = 0;
  TimeUs wire_free_us_ = 0;
  std::uint64_t frames_on_wire_ = 0;
};

}  // namespace visforce::hal::posix
