#include "hal/posix/inproc_can_bus.hpp"

#include <algorithm>
#include <stdexcept>

namespace visforce::hal::posix {
namespace {

CanFrame state_error_frame(TimeUs t_us, int tec, int rec, bool bus_off, bool restarted) {
  CanFrame e;
  e.len = 8;
  e.timestamp_us = t_us;
  e.can_id = kCanErrFlag | kCanErrCnt;
  if (bus_off) {
    e.can_id |= kCanErrBusOff;
  } else if (restarted) {
    e.can_id |= kCanErrRestarted;
  } else {
    e.can_id |= kCanErrCrtl;
    std::uint8_t s = kCanErrCrtlActive;
    if (tec >= 128) {
      s = kCanErrCrtlTxPassive;
    } else if (rec >= 128) {
      s = kCanErrCrtlRxPassive;
    } else if (tec >= 96) {
      s = kCanErrCrtlTxWarning;
    } else if (rec >= 96) {
      s = kCanErrCrtlRxWarning;
    }
    e.data[1] = s;
  }
  e.data[6] = static_cast<std::uint8_t>(std::min(tec, 255));
  e.data[7] = static_cast<std::uint8_t>(std::min(rec, 255));
  return e;
}

CanBusState state_of(int tec, int rec, bool bus_off) {
  if (bus_off) return CanBusState::bus_off;
  if (tec >= 128 || rec >= 128) return CanBusState::error_passive;
  if (tec >= 96 || rec >= 96) return CanBusState::error_warning;
  return CanBusState::error_active;
}

}  // namespace

// ---- Node ----

HalStatus InProcessCanBus::Node::send(const CanFrame& frame, TimeUs deadline_us) {
  if (!is_valid_frame(frame)) return HalStatus::invalid_argument;
  if (bus_off_) return HalStatus::bus_off;
  if (deadline_us < bus_.now_) {
    ++stats_.tx_deadline_missed;
    return HalStatus::deadline_missed;
  }
  if (tx_.size() >= bus_.config_.tx_capacity) {
    ++stats_.tx_deadline_missed;
    return HalStatus::deadline_missed;
  }
  CanFrame f = frame;
  f.timestamp_us = 0;
  tx_.push_back(Queued{f, bus_.now_, deadline_us});
  return HalStatus::ok;
}

HalStatus InProcessCanBus::Node::receive(CanFrame& out) {
  if (rx_.empty()) return HalStatus::empty;
  out = rx_.front();
  rx_.pop_front();
  return HalStatus::ok;
}

HalStatus InProcessCanBus::Node::set_filters(const CanFilter* filters, std::size_t count) {
  filters_.assign(filters, filters + count);
  return HalStatus::ok;
}

CanBusState InProcessCanBus::Node::state() const { return state_of(tec_, rec_, bus_off_); }

void InProcessCanBus::Node::deliver(const CanFrame& f) {
  if (bus_off_) return;
  if (!filter_accepts(filters_.data(), filters_.size(), f)) return;
  if (rx_.size() >= bus_.config_.rx_capacity) {
    ++stats_.rx_overruns;
    return;
  }
  rx_.push_back(f);
  if (f.is_error()) {
    ++stats_.error_frames;
  } else {
    ++stats_.rx_frames;
  }
}

void InProcessCanBus::Node::set_counters(int tec, int rec, TimeUs t_us) {
  const CanBusState before = state();
  tec_ = std::max(0, tec);
  rec_ = std::clamp(rec, 0, 255);
  stats_.tx_error_counter = static_cast<std::uint8_t>(std::min(tec_, 255));
  stats_.rx_error_counter = static_cast<std::uint8_t>(rec_);
  if (tec_ > 255) {
    bus_.go_bus_off(*this, t_us, bus_.config_.bus_off_recovery_us);
    return;
  }
  const CanBusState after = state();
  if (after != before) bus_.schedule(t_us, state_error_frame(t_us, tec_, rec_, false, false), nullptr, this);
}

// ---- Bus ----

InProcessCanBus::InProcessCanBus(Config config)
    : config_(std::move(config)), rng_(config_.seed), rule_rng_(config_.seed ^ 0xC0FFEE5EEDull) {
  if (config_.bitrate == 0) throw std::invalid_argument("InProcessCanBus: bit rate must be positive");
}

InProcessCanBus::Node& InProcessCanBus::attach(std::string name) {
  nodes_.push_back(std::unique_ptr<Node>(new Node(*this, std::move(name))));
  return *nodes_.back();
}

InProcessCanBus::Node* InProcessCanBus::find_node(const std::string& name) {
  for (auto& n : nodes_) {
    if (n->name() == name) return n.get();
  }
  return nullptr;
}

std::uint32_t InProcessCanBus::frame_bits(const CanFrame& f) {
  const std::uint32_t data_bits = f.is_rtr() ? 0u : 8u * std::min<std::uint32_t>(f.len, 8u);
  return (f.is_extended() ? 67u : 47u) + data_bits;
}

std::uint32_t InProcessCanBus::arbitration_key(const CanFrame& f) {
  const std::uint32_t rtr = f.is_rtr() ? 1u : 0u;
  if (!f.is_extended()) return ((f.can_id & kCanSffMask) << 21) | (rtr << 20);
  const std::uint32_t id = f.can_id & kCanEffMask;
  const std::uint32_t base = id >> 18;
  const std::uint32_t ext = id & 0x3FFFFu;
  return (base << 21) | (1u << 20) | (1u << 19) | (ext << 1) | rtr;
}

void InProcessCanBus::schedule(TimeUs at_us, const CanFrame& f, const Node* sender, Node* target) {
  CanFrame stamped = f;
  stamped.timestamp_us = at_us;
  deliveries_.emplace(at_us, Delivery{stamped, sender, target});
}

void InProcessCanBus::go_bus_off(Node& n, TimeUs t_us, TimeUs duration_us) {
  if (n.bus_off_) return;
  n.bus_off_ = true;
  n.restart_at_us_ = duration_us > 0 ? t_us + duration_us : 0;
  ++n.stats_.bus_off_events;
  n.stats_.tx_deadline_missed += static_cast<std::uint32_t>(n.tx_.size());
  n.tx_.clear();
  // The bus-off report reaches the node itself even though it no longer receives.
  CanFrame e = state_error_frame(t_us, n.tec_, n.rec_, true, false);
  e.timestamp_us = t_us;
  if (n.rx_.size() < config_.rx_capacity) {
    n.rx_.push_back(e);
    ++n.stats_.error_frames;
  }
}

void InProcessCanBus::force_bus_off(Node& node, TimeUs duration_us) {
  node.tec_ = 256;
  node.stats_.tx_error_counter = 255;
  go_bus_off(node, now_, duration_us);
}

void InProcessCanBus::restart(Node& n) {
  if (!n.bus_off_) return;
  n.bus_off_ = false;
  n.restart_at_us_ = 0;
  n.tec_ = 0;
  n.rec_ = 0;
  n.stats_.tx_error_counter = 0;
  n.stats_.rx_error_counter = 0;
  schedule(now_, state_error_frame(now_, 0, 0, false, true), nullptr, &n);
}

void InProcessCanBus::schedule_bus_off(Node& node, TimeUs at_us, TimeUs duration_us) {
  bus_offs_.push_back(ScheduledBusOff{&node, at_us, duration_us, false});
}

void InProcessCanBus::scheduled_bus_offs_until(TimeUs t_us) {
  for (ScheduledBusOff& b : bus_offs_) {
    if (b.done || b.at_us > t_us) continue;
    b.done = true;
    if (b.node->bus_off_) continue;
    ++bus_offs_injected_;
    const TimeUs saved = now_;
    now_ = std::max(b.at_us, now_);
    force_bus_off(*b.node, b.duration_us);
    now_ = saved;
  }
}

std::size_t InProcessCanBus::add_fault_rule(const CanFaultRule& rule) {
  rules_.push_back(rule);
  return rules_.size() - 1;
}

FrameFate InProcessCanBus::rule_fate(CanFrame& f, const Node& sender, TimeUs start_us, TimeUs& extra_delay_us) {
  for (CanFaultRule& r : rules_) {
    // One draw per rule and frame, whatever happens, so that the sequence does not depend on
    // the rates or the windows of the other rules.
    const double u = rule_rng_.uniform();
    if (!r.active_at(start_us) || (!r.sender.empty() && r.sender != sender.name())) continue;
    using K = CanFaultRule::Kind;
    if (r.kind == K::burst) {
      if (r.next_burst_us < 0) r.next_burst_us = r.from_us;
      if (r.burst_left == 0 && start_us >= r.next_burst_us) {
        r.burst_left = r.burst_frames;
        r.next_burst_us = r.burst_period_us > 0 ? r.next_burst_us + r.burst_period_us : std::numeric_limits<TimeUs>::max();
        while (r.next_burst_us <= start_us) r.next_burst_us += r.burst_period_us;
      }
      if (r.burst_left == 0) continue;
      --r.burst_left;
      ++r.injected;
      return FrameFate::drop;
    }
    if (!(u < r.rate)) continue;
    ++r.injected;
    switch (r.kind) {
      case K::drop: return FrameFate::drop;
      case K::corrupt: return FrameFate::corrupt;
      case K::delay: extra_delay_us = r.delay_us; return FrameFate::delay;
      case K::wrong_id:
        f.can_id = (r.wrong_id & kCanEffMask) | (r.wrong_id > kCanSffMask ? kCanEffFlag : 0u) | (f.can_id & kCanRtrFlag);
        return FrameFate::wrong_id;
      case K::burst: break;
    }
  }
  return FrameFate::deliver;
}

void InProcessCanBus::recover_until(TimeUs t_us) {
  for (auto& n : nodes_) {
    if (n->bus_off_ && n->restart_at_us_ != 0 && n->restart_at_us_ <= t_us) {
      const TimeUs saved = now_;
      now_ = n->restart_at_us_;
      restart(*n);
      now_ = saved;
    }
  }
}

void InProcessCanBus::deliver_until(TimeUs t_us) {
  while (!deliveries_.empty() && deliveries_.begin()->first <= t_us) {
    const Delivery d = deliveries_.begin()->second;
    deliveries_.erase(deliveries_.begin());
    if (d.target != nullptr) {
      // State reports go to their node even when it is bus-off.
      if (d.target->rx_.size() < config_.rx_capacity) {
        d.target->rx_.push_back(d.frame);
        ++d.target->stats_.error_frames;
      } else {
        ++d.target->stats_.rx_overruns;
      }
      continue;
    }
    for (auto& n : nodes_) {
      if (n.get() != d.sender) n->deliver(d.frame);
    }
  }
}

void InProcessCanBus::transmit_until(TimeUs t_us) {
  for (;;) {
    // Drop frames whose deadline passed before they could start.
    TimeUs earliest = -1;
    for (auto& n : nodes_) {
      while (!n->tx_.empty()) {
        const auto& q = n->tx_.front();
        const TimeUs start = std::max(wire_free_us_, q.enqueued_us);
        if (start <= q.deadline_us) break;
        ++n->stats_.tx_deadline_missed;
        n->tx_.pop_front();
      }
      if (!n->tx_.empty()) {
        const TimeUs e = n->tx_.front().enqueued_us;
        if (earliest < 0 || e < earliest) earliest = e;
      }
    }
    if (earliest < 0) return;
    const TimeUs start = std::max(wire_free_us_, earliest);
    if (start > t_us) return;
    // Arbitration among the heads queued by `start`.
    Node* winner = nullptr;
    std::uint32_t best = 0;
    for (auto& n : nodes_) {
      if (n->tx_.empty() || n->tx_.front().enqueued_us > start) continue;
      const std::uint32_t key = arbitration_key(n->tx_.front().frame);
      if (winner == nullptr || key < best) {
        winner = n.get();
        best = key;
      }
    }
    CanFrame f = winner->tx_.front().frame;
    winner->tx_.pop_front();
    const auto bits = static_cast<TimeUs>(frame_bits(f));
    const TimeUs duration = (bits * 1'000'000 + config_.bitrate - 1) / config_.bitrate;
    const TimeUs end = start + duration;
    wire_free_us_ = end;
    ++frames_on_wire_;

    FrameFate fate = rng_.fate(config_.faults, f);
    TimeUs extra = fate == FrameFate::delay ? config_.faults.delay_us : 0;
    if (fate == FrameFate::deliver && !rules_.empty() && !f.is_error()) fate = rule_fate(f, *winner, start, extra);
    if (fate == FrameFate::corrupt) {
      // Every receiver flags the CRC error; the frame is lost (no retransmission modelled).
      ++winner->stats_.bus_errors;
      winner->set_counters(winner->tec_ + 8, winner->rec_, end);
      for (auto& n : nodes_) {
        if (n.get() == winner || n->bus_off_) continue;
        ++n->stats_.bus_errors;
        n->set_counters(n->tec_, n->rec_ + 1, end);
        schedule(end + config_.latency_us, crc_error_frame(end, static_cast<std::uint8_t>(std::min(n->tec_, 255)),
                                                           static_cast<std::uint8_t>(n->rec_)),
                 nullptr, n.get());
      }
      if (tap_) {
        CanFrame e = crc_error_frame(end, 0, 0);
        tap_(e, *winner);
      }
      continue;
    }
    ++winner->stats_.tx_frames;
    if (winner->tec_ > 0) winner->set_counters(winner->tec_ - 1, winner->rec_, end);
    for (auto& n : nodes_) {
      if (n.get() != winner && n->rec_ > 0 && !n->bus_off_) n->set_counters(n->tec_, n->rec_ - 1, end);
    }
    if (tap_) {
      CanFrame stamped = f;
      stamped.timestamp_us = end;
      tap_(stamped, *winner);
    }
    if (fate == FrameFate::drop) continue;
    schedule(end + config_.latency_us + extra, f, winner, nullptr);
  }
}

void InProcessCanBus::advance_to(TimeUs t_us) {
  if (t_us < now_) return;
  // Step through the events in time order so that a delivery can trigger nothing out of order.
  for (;;) {
    const auto next = next_event_us();
    if (!next || *next > t_us) break;
    const TimeUs t = std::max(*next, now_);
    now_ = t;
    scheduled_bus_offs_until(t);
    recover_until(t);
    transmit_until(t);
    deliver_until(t);
  }
  now_ = t_us;
  scheduled_bus_offs_until(t_us);
  recover_until(t_us);
  transmit_until(t_us);
  deliver_until(t_us);
}

std::optional<TimeUs> InProcessCanBus::next_event_us() const {
  std::optional<TimeUs> best;
  auto consider = [&best](TimeUs t) {
    if (!best || t < *best) best = t;
  };
  if (!deliveries_.empty()) consider(deliveries_.begin()->first);
  for (const auto& n : nodes_) {
    if (!n->tx_.empty()) {
      consider(std::max({wire_free_us_, n->tx_.front().enqueued_us, now_}));
    }
    if (n->bus_off_ && n->restart_at_us_ != 0) consider(n->restart_at_us_);
  }
  for (const ScheduledBusOff& b : bus_offs_) {
    if (!b.done) consider(std::max(b.at_us, now_));
  }
  return best;
}

}  // namespace visforce::hal::posix
