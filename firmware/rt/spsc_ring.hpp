#pragma once
// Fixed-capacity single-producer single-consumer ring for message streams (log records,
// events), wait-free on both sides.
//
// Head (consumer) and tail (producer) are free-running 32-bit counters; the slot of counter c is
// c mod N, which is why N must be a power of two (it then divides 2³² and the counters may wrap).
// The producer publishes a slot with a release store of tail, the consumer frees it with a
// release store of head; each side acquires the other's counter before touching a slot.
//
// push() never blocks: when the ring is full the message is dropped and counted. Every attempt
// takes the next sequence number (1, 2, ...), dropped or not, so the consumer sees a gap where
// messages were lost. try_push() is for producers that would rather retry: a full ring leaves
// no trace.

#include <atomic>
#include <cstdint>

#include "core/types.hpp"

namespace visforce::rt {

static_assert(std::atomic<std::uint32_t>::is_always_lock_free,
              "rings need lock-free 32-bit atomics (LDREX/STREX on Cortex-M7)");

template <class T, std::uint32_t N>
class SpscRing {
  static_assert(N >= 2 && (N & (N - 1)) == 0, "SpscRing capacity must be a power of two");

 public:
  struct Message {
    T value{};
    std::uint32_t sequence = 0;  ///< 1, 2, ... per push attempt (gaps = drops)
    TimeUs stamp = 0;            ///< µs, from the producer
  };

  static constexpr std::uint32_t capacity() { return N; }

  SpscRing() = default;
  SpscRing(const SpscRing&) = delete;
  SpscRing& operator=(const SpscRing&) = delete;

  // ---- producer side ----

  /// Appends a message; when the ring is full it is dropped, counted, and false returned.
  bool push(const T& value, TimeUs stamp) {
    const std::uint32_t seq = ++attempts_;
    if (!store(value, seq, stamp)) {
      dropped_.store(dropped_.load(std::memory_order_relaxed) + 1, std::memory_order_relaxed);
      return false;
    }
    return true;
  }

  /// Appends a message if there is room; otherwise returns false and changes nothing.
  bool try_push(const T& value, TimeUs stamp) {
    if (!store(value, attempts_ + 1, stamp)) return false;
    ++attempts_;
    return true;
  }

  /// Messages dropped by push() because the ring was full (readable from either side).
  std::uint32_t dropped() const { return dropped_.load(std::memory_order_relaxed); }

  // ---- consumer side ----

  /// Takes the oldest message; false when the ring is empty.
  bool pop(Message& out) {
    const std::uint32_t h = head_.load(std::memory_order_relaxed);
    if (h == tail_.load(std::memory_order_acquire)) return false;
    out = slots_[h & kMask];
    head_.store(h + 1, std::memory_order_release);
    if (out.sequence - last_sequence_ > 1) lost_ += out.sequence - last_sequence_ - 1;
    last_sequence_ = out.sequence;
    return true;
  }

  /// Messages the consumer has seen to be missing (sequence gaps so far).
  std::uint32_t lost() const { return lost_; }

  // ---- either side ----

  /// Messages in the ring; exact for a quiescent ring, a bound while the other side runs
  /// (the producer sees at most this many, the consumer at least this many).
  std::uint32_t size() const {
    return tail_.load(std::memory_order_acquire) - head_.load(std::memory_order_acquire);
  }
  bool empty() const { return size() == 0; }

 private:
  static constexpr std::uint32_t kMask = N - 1;

  bool store(const T& value, std::uint32_t seq, TimeUs stamp) {
    const std::uint32_t t = tail_.load(std::memory_order_relaxed);
    if (t - head_.load(std::memory_order_acquire) == N) return false;
    Message& m = slots_[t & kMask];
    m.value = value;
    m.sequence = seq;
    m.stamp = stamp;
    tail_.store(t + 1, std::memory_order_release);
    return true;
  }

  Message slots_[N];
  // Producer-written.
  alignas(64) std::atomic<std::uint32_t> tail_{0};
  std::atomic<std::uint32_t> dropped_{0};
  std::uint32_t attempts_ = 0;
  // Consumer-written.
  alignas(64) std::atomic<std::uint32_t> head_{0};
  std::uint32_t last_sequence_ = 0;
  std::uint32_t lost_ = 0;
};

}  // namespace visforce::rt
