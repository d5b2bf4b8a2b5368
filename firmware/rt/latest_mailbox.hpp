#pragma once
// Latest-value mailbox between one writer and one reader: a triple buffer.
//
// Three slots. The writer owns one, the reader owns one, the third ("back") is in between. One
// 32-bit atomic word holds the index of the back slot and a dirty bit. Publishing swaps the
// writer's slot with the back slot (one exchange, release: the message is visible before the
// index); fetching swaps the reader's slot with the back slot when the dirty bit is set (one
// exchange, acquire). Neither side ever waits or retries, so either may preempt the other at
// any instruction, as control preempts vision on the board. A seqlock would not do: a reader
// that preempts a writer in mid-write would spin forever. docs/realtime.md has the details.
//
// Every message carries a generation (1, 2, 3, ... per publish; 0 = never written) and a time
// stamp, so that the reader can tell a new message from the one it already has, count the
// messages it never saw, and refuse data older than a maximum age (as PX4's uORB does).

#include <atomic>
#include <cstdint>

#include "core/types.hpp"

namespace visforce::rt {

static_assert(std::atomic<std::uint32_t>::is_always_lock_free,
              "mailboxes need lock-free 32-bit atomics (LDREX/STREX on Cortex-M7)");

/// What a fetch found.
enum class ReadStatus : std::uint8_t {
  no_data = 0,  ///< nothing has been published yet
  new_data,     ///< a message not seen before (see ReadInfo::lost for skipped ones)
  unchanged,    ///< the message of the previous fetch, still younger than max_age
  stale,        ///< the newest message is older than max_age (new or not): do not use it
};

const char* to_string(ReadStatus s);

struct ReadInfo {
  ReadStatus status = ReadStatus::no_data;
  bool is_new = false;           ///< the generation differs from the previous fetch's
  std::uint32_t generation = 0;  ///< of the message held now (0: none)
  std::uint32_t lost = 0;        ///< published but never fetched since the previous new one
  TimeUs stamp = 0;              ///< the message's time stamp (µs)
  TimeUs age = 0;                ///< now − stamp (µs)

  /// True when the value may be used: it exists and is not stale.
  bool usable() const { return status == ReadStatus::new_data || status == ReadStatus::unchanged; }
};

/// Single writer, single reader. T must be copy-assignable; it is copied once per write() and
/// never by fetch() (the reader reads its own slot in place).
template <class T>
class LatestMailbox {
 public:
  LatestMailbox() = default;
  LatestMailbox(const LatestMailbox&) = delete;
  LatestMailbox& operator=(const LatestMailbox&) = delete;

  // ---- writer side ----

  /// Publishes a copy of `value` stamped `stamp` (µs). Wait-free.
  void write(const T& value, TimeUs stamp) {
    write_slot() = value;
    publish(stamp);
  }

  /// The writer's slot, to fill in place before publish(). Holds an old message's contents.
  T& write_slot() { return slots_[write_index_].value; }

  /// Publishes the writer's slot. Wait-free.
  void publish(TimeUs stamp) {
    Slot& s = slots_[write_index_];
    if (++generation_ == 0) generation_ = 1;  // 0 means "never written": skipped at the wrap
    s.generation = generation_;
    s.stamp = stamp;
    const std::uint32_t old = state_.exchange(write_index_ | kDirty, std::memory_order_acq_rel);
    write_index_ = old & kIndexMask;
  }

  /// Generation of the last message published (writer side): the number of messages
  /// published so far, until it wraps after 2³² − 1.
  std::uint32_t published() const { return generation_; }

  // ---- reader side ----

  /// Takes the newest message if one was published since the last fetch, and reports on the
  /// message now held. A message is stale when now − stamp > max_age_us. Wait-free.
  ReadInfo fetch(TimeUs now, TimeUs max_age_us) {
    if (state_.load(std::memory_order_relaxed) & kDirty) {
      const std::uint32_t old = state_.exchange(read_index_, std::memory_order_acq_rel);
      read_index_ = old & kIndexMask;
    }
    const Slot& s = slots_[read_index_];
    ReadInfo info;
    info.generation = s.generation;
    if (s.generation == 0) return info;  // no_data
    info.stamp = s.stamp;
    info.age = now - s.stamp;
    info.is_new = s.generation != last_generation_;
    if (info.is_new) {
      // Modulo 2³²; across the wrap the skipped generation 0 is not a lost message.
      const bool wrapped = last_generation_ != 0 && s.generation < last_generation_;
      info.lost = s.generation - last_generation_ - 1 - (wrapped ? 1u : 0u);
      last_generation_ = s.generation;
    }
    if (info.age > max_age_us) {
      info.status = ReadStatus::stale;
    } else {
      info.status = info.is_new ? ReadStatus::new_data : ReadStatus::unchanged;
    }
    return info;
  }

  /// The message held by the reader (from the last fetch()); valid until the next fetch().
  const T& value() const { return slots_[read_index_].value; }

  /// fetch(), then a copy of the value into `out` when there is one.
  ReadInfo read(T& out, TimeUs now, TimeUs max_age_us) {
    const ReadInfo info = fetch(now, max_age_us);
    if (info.status != ReadStatus::no_data) out = value();
    return info;
  }

 protected:
  /// Writer side, before any concurrent use: the generation the next publish() follows (tests
  /// of the 2³² wrap use it).
  void set_last_generation(std::uint32_t g) { generation_ = g; }

 private:
  static constexpr std::uint32_t kIndexMask = 0x3u;
  static constexpr std::uint32_t kDirty = 0x4u;

  struct alignas(64) Slot {  // one cache line apart on hosts; harmless on the board
    T value{};
    std::uint32_t generation = 0;
    TimeUs stamp = 0;
  };

  Slot slots_[3];
  alignas(64) std::atomic<std::uint32_t> state_{1};  // back = slot 1, clean
  // Writer-only state.
  std::uint32_t write_index_ = 0;
  std::uint32_t generation_ = 0;
  // Reader-only state, on its own line.
  alignas(64) std::uint32_t read_index_ = 2;
  std::uint32_t last_generation_ = 0;
};

}  // namespace visforce::rt
