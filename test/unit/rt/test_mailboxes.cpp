// Mailboxes: semantics in single-threaded sequences (including a reader that "preempts" a writer
// in mid-message), then stress with a real writer and reader thread (run under host-tsan too).
// Messages are 128 bytes whose every word derives from one sequence number, so a torn read,
// a message from the wrong generation or a mixed-up slot shows as an inconsistent message.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cstdint>
#include <memory>
#include <thread>

#include "no_allocation.hpp"
#include "rt/latest_mailbox.hpp"
#include "rt/spsc_ring.hpp"

namespace visforce::rt {
namespace {

#if defined(__SANITIZE_THREAD__)
constexpr bool kTsan = true;
#elif defined(__has_feature)
#if __has_feature(thread_sanitizer)
constexpr bool kTsan = true;
#else
constexpr bool kTsan = false;
#endif
#else
constexpr bool kTsan = false;
#endif

// Messages per stress test: 1 M (4 M over the four tests) natively, half as many under TSAN, which
// slows every access by an order of magnitude.
constexpr std::uint32_t kStressMessages = kTsan ? 500'000 : 1'000'000;

// Waiting without hogging a core: spin briefly (fast hand-over when both threads have a core),
// then sleep. The test machine may have fewer free cores than busy threads; a thread that
// yields stays runnable and waits behind everyone else, a thread that sleeps is woken promptly.
class Backoff {
 public:
  void pause() {
    if (++spins_ < 64) return;
    spins_ = 0;
    std::this_thread::sleep_for(std::chrono::microseconds(20));
  }

 private:
  int spins_ = 0;
};

struct Payload {
  std::uint64_t seq = 0;
  std::uint64_t words[15] = {};
};
static_assert(sizeof(Payload) == 128);

Payload make_payload(std::uint64_t seq) {
  Payload p;
  p.seq = seq;
  for (std::uint64_t k = 0; k < 15; ++k) p.words[k] = seq * 0x9E3779B97F4A7C15ull + k;
  return p;
}

bool consistent(const Payload& p) {
  for (std::uint64_t k = 0; k < 15; ++k) {
    if (p.words[k] != p.seq * 0x9E3779B97F4A7C15ull + k) return false;
  }
  return true;
}

// ---------------------------------------------------------------- LatestMailbox, sequences

TEST(LatestMailbox, ReportsNoDataNewUnchangedLostAndStale) {
  LatestMailbox<Payload> mb;
  ReadInfo info = mb.fetch(0, 1000);
  EXPECT_EQ(info.status, ReadStatus::no_data);
  EXPECT_FALSE(info.usable());

  mb.write(make_payload(7), 100);
  info = mb.fetch(150, 1000);
  EXPECT_EQ(info.status, ReadStatus::new_data);
  EXPECT_TRUE(info.is_new);
  EXPECT_EQ(info.generation, 1u);
  EXPECT_EQ(info.lost, 0u);
  EXPECT_EQ(info.stamp, 100);
  EXPECT_EQ(info.age, 50);
  EXPECT_EQ(mb.value().seq, 7u);

  info = mb.fetch(400, 1000);
  EXPECT_EQ(info.status, ReadStatus::unchanged);
  EXPECT_FALSE(info.is_new);
  EXPECT_TRUE(info.usable());

  // Three writes between two fetches: the newest is taken, two are lost.
  for (std::uint64_t s = 8; s <= 10; ++s) mb.write(make_payload(s), static_cast<TimeUs>(s * 100));
  EXPECT_EQ(mb.published(), 4u);
  info = mb.fetch(1050, 1000);
  EXPECT_EQ(info.status, ReadStatus::new_data);
  EXPECT_EQ(info.generation, 4u);
  EXPECT_EQ(info.lost, 2u);
  EXPECT_EQ(mb.value().seq, 10u);
  EXPECT_TRUE(consistent(mb.value()));

  // Too old: stale, and not usable.
  info = mb.fetch(1000 + 1001, 1000);
  EXPECT_EQ(info.status, ReadStatus::stale);
  EXPECT_FALSE(info.usable());
  // A new message that is already too old is new, but stale.
  mb.write(make_payload(11), 0);
  info = mb.fetch(5000, 1000);
  EXPECT_TRUE(info.is_new);
  EXPECT_EQ(info.status, ReadStatus::stale);
  EXPECT_STREQ(to_string(ReadStatus::stale), "stale");
  EXPECT_STREQ(to_string(ReadStatus::new_data), "new_data");
}

TEST(LatestMailbox, AReaderPreemptingAWriterMidMessageGetsTheLastCompleteOne) {
  // The board's situation: the control step (reader) interrupts the vision step (writer) while
  // it is filling a message. The reader must neither wait nor see the half-written message.
  LatestMailbox<Payload> mb;
  mb.write(make_payload(1), 10);
  Payload& w = mb.write_slot();
  w.seq = 2;
  for (int k = 0; k < 7; ++k) w.words[k] = 0xdeadbeef;  // half-written
  ReadInfo info = mb.fetch(20, 100);  // "preempts" here
  EXPECT_EQ(info.status, ReadStatus::new_data);
  EXPECT_EQ(mb.value().seq, 1u);
  EXPECT_TRUE(consistent(mb.value()));
  // The writer finishes and publishes; the next fetch has it.
  w = make_payload(2);
  mb.publish(30);
  info = mb.fetch(40, 100);
  EXPECT_EQ(info.generation, 2u);
  EXPECT_EQ(mb.value().seq, 2u);
  EXPECT_TRUE(consistent(mb.value()));
}

struct WrapMailbox : LatestMailbox<std::uint32_t> {
  using LatestMailbox::set_last_generation;
};

TEST(LatestMailbox, GenerationWrapSkipsZeroAndCountsLostCorrectly) {
  WrapMailbox a;
  a.set_last_generation(0xFFFFFFFEu);
  a.write(1, 0);  // generation 2³² − 1
  ReadInfo info = a.fetch(0, 10);
  EXPECT_EQ(info.generation, 0xFFFFFFFFu);
  a.write(2, 0);  // 0 is skipped: generation 1
  info = a.fetch(0, 10);
  EXPECT_EQ(info.status, ReadStatus::new_data);
  EXPECT_EQ(info.generation, 1u);
  EXPECT_EQ(info.lost, 0u);

  WrapMailbox b;
  b.set_last_generation(0xFFFFFFFCu);
  b.write(1, 0);  // 2³² − 3, seen
  EXPECT_EQ(b.fetch(0, 10).generation, 0xFFFFFFFDu);
  for (std::uint32_t v = 2; v <= 5; ++v) b.write(v, 0);  // 2³²−2, 2³²−1, 1, 2
  info = b.fetch(0, 10);
  EXPECT_EQ(info.generation, 2u);
  EXPECT_EQ(info.lost, 3u);
  EXPECT_EQ(b.value(), 5u);
}

TEST(LatestMailbox, ReadCopiesAndNothingAllocates) {
  LatestMailbox<Payload> mb;
  Payload out;
  ReadInfo info;
  EXPECT_NO_ALLOCATION({
    for (std::uint64_t s = 1; s <= 100; ++s) {
      mb.write(make_payload(s), static_cast<TimeUs>(s));
      info = mb.read(out, static_cast<TimeUs>(s), 10);
    }
  });
  EXPECT_EQ(info.status, ReadStatus::new_data);
  EXPECT_EQ(out.seq, 100u);
  EXPECT_TRUE(consistent(out));
}

// ---------------------------------------------------------------- LatestMailbox, threads

TEST(LatestMailboxStress, NoTornReadsAndEveryMessageIsReadOrCountedLost) {
  LatestMailbox<Payload> mb;
  const std::uint32_t n = kStressMessages;
  std::thread writer([&] {
    for (std::uint32_t s = 1; s <= n; ++s) mb.write(make_payload(s), static_cast<TimeUs>(s));
  });
  std::uint64_t fresh = 0, lost = 0, torn = 0, order = 0;
  Backoff backoff;
  std::uint32_t last = 0;
  while (last < n) {
    const ReadInfo info = mb.fetch(static_cast<TimeUs>(n) + 1, static_cast<TimeUs>(n) + 1);
    if (!info.is_new) {
      backoff.pause();
      continue;
    }
    const Payload& p = mb.value();
    if (!consistent(p) || p.seq != info.generation || info.stamp != static_cast<TimeUs>(p.seq)) {
      ++torn;
    }
    if (info.generation <= last || info.lost != info.generation - last - 1) ++order;
    ++fresh;
    lost += info.lost;
    last = info.generation;
  }
  writer.join();
  EXPECT_EQ(torn, 0u);
  EXPECT_EQ(order, 0u);
  EXPECT_EQ(fresh + lost, n);
  EXPECT_GT(fresh, 1u);
  EXPECT_EQ(mb.published(), n);
}

// ---------------------------------------------------------------- SpscRing, sequences

TEST(SpscRing, FifoDropsWhenFullAndTheConsumerSeesTheGap) {
  SpscRing<Payload, 4> ring;
  static_assert(SpscRing<Payload, 4>::capacity() == 4);
  SpscRing<Payload, 4>::Message m;
  EXPECT_FALSE(ring.pop(m));
  EXPECT_TRUE(ring.empty());
  for (std::uint64_t s = 1; s <= 4; ++s) EXPECT_TRUE(ring.push(make_payload(s), 10 * s));
  EXPECT_EQ(ring.size(), 4u);
  EXPECT_FALSE(ring.push(make_payload(5), 50));  // full: dropped
  EXPECT_FALSE(ring.try_push(make_payload(6), 60));  // full: refused, not counted
  EXPECT_EQ(ring.dropped(), 1u);
  for (std::uint32_t s = 1; s <= 4; ++s) {
    ASSERT_TRUE(ring.pop(m));
    EXPECT_EQ(m.sequence, s);
    EXPECT_EQ(m.value.seq, s);
    EXPECT_EQ(m.stamp, 10 * static_cast<TimeUs>(s));
  }
  EXPECT_FALSE(ring.pop(m));
  EXPECT_EQ(ring.lost(), 0u);
  // The drop shows as a gap at the next message: attempt 5 was dropped, 6 was never made.
  EXPECT_TRUE(ring.push(make_payload(7), 70));
  ASSERT_TRUE(ring.pop(m));
  EXPECT_EQ(m.sequence, 6u);
  EXPECT_EQ(ring.lost(), 1u);
  EXPECT_EQ(ring.lost(), ring.dropped());
}

TEST(SpscRing, IndicesWrapAroundTheBufferManyTimes) {
  SpscRing<std::uint32_t, 8> ring;
  SpscRing<std::uint32_t, 8>::Message m;
  std::uint32_t expect = 0;
  for (std::uint32_t i = 0; i < 100'000; ++i) {
    ASSERT_TRUE(ring.push(i, i));
    if (i % 3 != 0) {
      while (ring.pop(m)) ASSERT_EQ(m.value, expect++);
    }
  }
  while (ring.pop(m)) ASSERT_EQ(m.value, expect++);
  EXPECT_EQ(expect, 100'000u);
}

TEST(SpscRing, NothingAllocates) {
  SpscRing<Payload, 16> ring;
  SpscRing<Payload, 16>::Message m;
  std::uint64_t sum = 0;
  EXPECT_NO_ALLOCATION({
    for (std::uint64_t s = 1; s <= 64; ++s) {
      ring.push(make_payload(s), 0);
      if (s % 2 == 0) {
        while (ring.pop(m)) sum += m.value.seq;
      }
    }
  });
  EXPECT_EQ(sum, 64u * 65u / 2u);
}

// ---------------------------------------------------------------- SpscRing, threads

constexpr std::uint32_t kRing = 1024;
using StressRing = SpscRing<Payload, kRing>;

// Pops n messages, expecting sequences 1..n with matching, intact payloads; returns the number
// of messages that were not.
std::uint32_t consume_in_order(StressRing& ring, std::uint32_t n) {
  StressRing::Message m;
  std::uint32_t next = 1, bad = 0;
  Backoff backoff;
  while (next <= n) {
    if (!ring.pop(m)) {
      backoff.pause();
      continue;
    }
    if (m.sequence != next || m.value.seq != next || !consistent(m.value)) ++bad;
    ++next;
  }
  return bad;
}

TEST(SpscRingStress, NoLossWhileBelowCapacity) {
  // The producer never has more than the capacity in flight, so push() must never fail and
  // every message must arrive, in order and intact.
  auto ring_storage = std::make_unique<StressRing>();  // 150 kB: not on the stack
  StressRing& ring = *ring_storage;
  const std::uint32_t n = kStressMessages;
  std::atomic<std::uint32_t> failed{0};
  std::thread producer([&] {
    for (std::uint32_t s = 1; s <= n; ++s) {
      Backoff wait;
      while (ring.size() >= kRing) wait.pause();
      if (!ring.push(make_payload(s), static_cast<TimeUs>(s))) failed.fetch_add(1);
    }
  });
  const std::uint32_t bad = consume_in_order(ring, n);
  producer.join();
  EXPECT_EQ(failed.load(), 0u);
  EXPECT_EQ(bad, 0u);
  EXPECT_EQ(ring.dropped(), 0u);
  EXPECT_EQ(ring.lost(), 0u);
  StressRing::Message m;
  EXPECT_FALSE(ring.pop(m));
}

TEST(SpscRingStress, RetryingProducerDeliversEverything) {
  auto ring_storage = std::make_unique<StressRing>();  // 150 kB: not on the stack
  StressRing& ring = *ring_storage;
  const std::uint32_t n = kStressMessages;
  std::thread producer([&] {
    for (std::uint32_t s = 1; s <= n; ++s) {
      Backoff wait;
      while (!ring.try_push(make_payload(s), static_cast<TimeUs>(s))) wait.pause();
    }
  });
  const std::uint32_t bad = consume_in_order(ring, n);
  producer.join();
  EXPECT_EQ(bad, 0u);
  EXPECT_EQ(ring.dropped(), 0u);
}

TEST(SpscRingStress, DropsAboveCapacityAreCountedAndSeenAsGaps) {
  // The producer never waits. It first overfills the ring while the consumer is held back
  // (at least n0 - capacity drops for sure), then both run freely.
  auto ring_storage = std::make_unique<StressRing>();  // 150 kB: not on the stack
  StressRing& ring = *ring_storage;
  const std::uint32_t n = kStressMessages, n0 = 4 * kRing;
  std::atomic<bool> go{false};
  std::thread producer([&] {
    for (std::uint32_t s = 1; s <= n; ++s) {
      if (s == n0 + 1) go.store(true, std::memory_order_release);
      // The stamp is derived from the attempt number, which equals the sequence number.
      ring.push(make_payload(s), static_cast<TimeUs>(s));
    }
    go.store(true, std::memory_order_release);
  });
  while (!go.load(std::memory_order_acquire)) std::this_thread::yield();
  StressRing::Message m;
  std::uint32_t received = 0, bad = 0, last = 0;
  Backoff backoff;
  bool producer_done = false;
  for (;;) {
    if (ring.pop(m)) {
      if (m.sequence <= last || m.value.seq != m.sequence || !consistent(m.value) ||
          m.stamp != static_cast<TimeUs>(m.sequence)) {
        ++bad;
      }
      last = m.sequence;
      ++received;
      continue;
    }
    if (producer_done) break;
    if (received + ring.dropped() == n) {  // everything pushed is accounted for
      producer.join();
      producer_done = true;
    } else {
      backoff.pause();
    }
  }
  EXPECT_EQ(bad, 0u);
  EXPECT_GE(ring.dropped(), n0 - kRing);
  EXPECT_EQ(received + ring.dropped(), n);
  EXPECT_EQ(ring.lost() + (n - last), ring.dropped());  // trailing drops show no gap yet
}

}  // namespace
}  // namespace visforce::rt
