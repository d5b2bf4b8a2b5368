// POSIX clock and periodic activation. Short real-time runs (tens of milliseconds); the
// assertions are on release times, which are exact, not on wake-up latency, which is not.
#include <gtest/gtest.h>
#include <sched.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <stdexcept>
#include <string>
#include <vector>

#include "hal/posix/cpu_affinity.hpp"
#include "hal/posix/pausable_time.hpp"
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

TEST(PausableTimeBase, APauseHoldsEmulatedTimeStillAndIsRecorded) {
  PausableTimeBase base(monotonic_now_us());
  base.pause(1000, 40'000);
  base.pause(9000, 2'500);
  const TimeUs now = base.now_us();
  EXPECT_LE(now, monotonic_now_us() - base.start_monotonic_us() - 42'500);
  EXPECT_EQ(base.monotonic_of(5000), base.start_monotonic_us() + 42'500 + 5000);
  EXPECT_EQ(base.stalls().count, 2u);
  EXPECT_EQ(base.stalls().total_us, 42'500);
  EXPECT_EQ(base.stalls().max_us, 40'000);
  EXPECT_EQ(base.stalls().at_us[1], 9000);
  EXPECT_EQ(base.stalls().length_us[1], 2'500);
}

TEST(PeriodicTimer, OnABaseAPauseWhileAsleepMovesTheReleaseInsteadOfMissingIt) {
  // A timer that does not pause sees another's pause as a later release: it sleeps on and
  // misses nothing, and its releases stay on the grid of emulated time.
  // A 100 ms period: a loaded host may delay the thread by some 10 ms, never by a period.
  PausableTimeBase base(monotonic_now_us());
  PeriodicTimer timer(100'000, base);
  const Activation first = timer.wait_next();
  const TimeUs mono0 = monotonic_now_us();
  base.pause(first.release_us, 50'000);
  const Activation a = timer.wait_next();
  EXPECT_EQ(a.missed, 0u);
  EXPECT_EQ(a.release_us, first.release_us + 100'000);
  EXPECT_GE(a.woke_us, a.release_us);
  EXPECT_GE(monotonic_now_us() - mono0, 50'000);  // slept through the pause
}

TEST(PeriodicTimer, ThePausingTimerTurnsAStallBeyondItsLimitIntoAPause) {
  // The step "stalls" for 30 ms (a host that did not run the thread): with a 5 ms limit the
  // base is paused by the stall and no release is missed; a stall within the limit is lateness.
  PausableTimeBase base(monotonic_now_us());
  PeriodicTimer timer(2000, base, 5000);
  const Activation first = timer.wait_next();
  ::usleep(30'000);
  const Activation a = timer.wait_next();
  EXPECT_EQ(a.missed, 0u);
  EXPECT_EQ(a.index, first.index + 1);
  EXPECT_EQ(a.release_us, first.release_us + 2000);
  ASSERT_GE(base.stalls().count, 1u);
  EXPECT_GE(base.stalls().total_us, 30'000 - 2000);
  // A loaded host may also have stalled the thread before the first release: the 30 ms one is
  // the pause recorded at the second release.
  const HostStallRecord& st = base.stalls();
  const std::size_t kept = std::min<std::size_t>(st.count, st.at_us.size());
  EXPECT_NE(std::find(st.at_us.begin(), st.at_us.begin() + static_cast<std::ptrdiff_t>(kept), a.release_us),
            st.at_us.begin() + static_cast<std::ptrdiff_t>(kept));
  EXPECT_LE(a.woke_us - a.release_us, 5000);
  EXPECT_EQ(timer.stats().missed_releases, first.missed);
}

TEST(PeriodicTimer, WithoutAPauseLimitAStallIsAnOverrunAsBefore) {
  PausableTimeBase base(monotonic_now_us());
  PeriodicTimer timer(2000, base);
  timer.wait_next();
  ::usleep(30'000);
  const Activation a = timer.wait_next();
  EXPECT_GE(a.missed, 10u);
  EXPECT_EQ(base.stalls().count, 0u);
}

TEST(PeriodicThread, PinsToTheCpuItIsGiven) {
  const std::vector<int> cpus = allowed_cpus();
  ASSERT_FALSE(cpus.empty());
  std::atomic<int> where{-2};
  PeriodicThread::Options o;
  o.name = "pinned";
  o.period_us = 2000;
  o.quiet = true;
  o.cpu = cpus.back();
  {
    PeriodicThread t(o, [&](const Activation&) { where.store(sched_getcpu()); });
    while (where.load() == -2) ::usleep(1000);
    EXPECT_NE(t.scheduling_note().find("CPU " + std::to_string(cpus.back())), std::string::npos) << t.scheduling_note();
  }
  EXPECT_EQ(where.load(), cpus.back());
}

TEST(PeriodicThread, APauseLimitWithoutATimeBaseIsRefused) {
  PeriodicThread::Options o;
  o.pause_beyond_us = 5000;
  EXPECT_THROW(PeriodicThread(o, [](const Activation&) {}), std::invalid_argument);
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
