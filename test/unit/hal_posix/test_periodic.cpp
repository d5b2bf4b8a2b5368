// POSIX clock and periodic activation. Short real-time runs (tens of milliseconds); the
// assertions are on release times, which are exact, not on wake-up latency, which is not.
#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <vector>

#include "hal/posix/periodic.hpp"
#include "hal/posix/posix_clock.hpp"

namespace {

using visforce::TimeUs;

using namespace visforce::hal;
using namespace visforce::hal::posix;

TEST(PosixClock, IsMonotonicMicroseconds) {
  PosixClock clock;
  const TimeUs a = clock.now_us();
  ::usleep(2000);
  const TimeUs b = clock.now_us();
  EXPECT_GE(b - a, 2000);
  EXPECT_LT(b - a, 2'000'000);
  EXPECT_GT(realtime_now_us(), 1'600'000'000'000'000);  // after 2020
}

TEST(PeriodicTimer, ReleasesOnAbsoluteTimes) {
  // Exact whatever the machine's load: releases sit on the period grid, and the index counts
  // every release including those a preempted test skipped.
  const TimeUs start = monotonic_now_us() + 1000;
  PeriodicTimer timer(2000, start);
  std::uint64_t expected_index = 0;
  std::uint64_t missed = 0;
  for (int i = 0; i < 10; ++i) {
    const Activation a = timer.wait_next();
    expected_index += a.missed;
    missed += a.missed;
    EXPECT_EQ(a.index, expected_index);
    EXPECT_EQ(a.release_us, start + static_cast<TimeUs>(a.index) * 2000);
    EXPECT_GE(a.woke_us, a.release_us);
    ++expected_index;
  }
  EXPECT_EQ(timer.stats().activations, 10u);
  EXPECT_EQ(timer.stats().missed_releases, missed);
}

TEST(PeriodicTimer, AnOverrunSkipsTheMissedReleases) {
  const TimeUs start = monotonic_now_us();
  PeriodicTimer timer(2000, start);
  const Activation first = timer.wait_next();
  ::usleep(7000);  // overrun: at least the releases 2 and 4 ms after it pass
  const Activation a = timer.wait_next();
  EXPECT_GE(a.missed, 2u);
  EXPECT_EQ(a.index, first.index + 1u + a.missed);
  EXPECT_EQ(a.release_us, start + static_cast<TimeUs>(a.index) * 2000);
  EXPECT_EQ(timer.stats().missed_releases, first.missed + a.missed);
}

TEST(PeriodicThread, RunsAndStopsAndSaysHowItIsScheduled) {
  std::atomic<int> steps{0};
  std::vector<TimeUs> releases;
  {
    PeriodicThread::Options o;
    o.name = "test";
    o.period_us = 2000;
    o.quiet = true;
    PeriodicThread t(o, [&](const Activation& a) {
      if (steps.load() < 8) releases.push_back(a.release_us);
      steps.fetch_add(1);
    });
    EXPECT_FALSE(t.scheduling_note().empty());
    if (!t.realtime()) {
      EXPECT_NE(t.scheduling_note().find("SCHED_OTHER"), std::string::npos);
    }
    while (steps.load() < 8) ::usleep(1000);
    t.stop();
    EXPECT_GE(t.activations(), 8u);
  }
  ASSERT_GE(releases.size(), 8u);
  for (std::size_t i = 1; i < releases.size(); ++i) EXPECT_EQ((releases[i] - releases[0]) % 2000, 0);
}

}  // namespace
