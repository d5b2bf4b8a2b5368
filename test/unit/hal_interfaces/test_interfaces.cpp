// The generic parts of the HAL interfaces: CAN frame helpers and filters, the manual clock, the
// deadline watchdog, and the three-buffer frame grabber (Appendix D roles) including a threaded
// run for ThreadSanitizer.
#include <gtest/gtest.h>

#include <atomic>
#include <cstring>
#include <thread>

#include "no_allocation.hpp"
#include "visforce/hal/hal.hpp"

namespace {

using namespace visforce;
using namespace visforce::hal;

TEST(CanFrameHelpers, IdentifiersFlagsAndValidity) {
  const std::uint8_t d[3] = {1, 2, 3};
  const CanFrame s = make_std_frame(0xFFF, d, 3);
  EXPECT_EQ(s.can_id, 0x7FFu);
  EXPECT_FALSE(s.is_extended());
  const std::uint8_t twelve[12] = {1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12};
  const CanFrame e = make_ext_frame(0x3FFFFFFF, twelve, 12);  // only 8 bytes are kept
  EXPECT_EQ(e.id(), 0x1FFFFFFFu);
  EXPECT_TRUE(e.is_extended());
  EXPECT_EQ(e.len, 8);
  CanFrame bad = s;
  bad.can_id = 0x800;
  EXPECT_FALSE(is_valid_frame(bad));
  bad = s;
  bad.len = 9;
  EXPECT_FALSE(is_valid_frame(bad));
  CanFrame err;
  err.can_id = kCanErrFlag | kCanErrBusOff;
  EXPECT_TRUE(err.is_error());
  EXPECT_EQ(err.id(), kCanErrBusOff);
  EXPECT_TRUE(is_valid_frame(err));
  CanFrame rtr = s;
  rtr.can_id |= kCanRtrFlag;
  rtr.data[0] = 99;  // remote frames carry no data: not compared
  CanFrame rtr2 = rtr;
  rtr2.data[0] = 1;
  EXPECT_TRUE(same_frame(rtr, rtr2));
}

TEST(CanFrameHelpers, MakeFrameKeepsFlagsAndAtMostEightBytes) {
  const CanFrame f = make_frame(0x1234u | kCanEffFlag, {1, 2, 3, 4, 5, 6, 7, 8, 9, 10});
  EXPECT_EQ(f.can_id, 0x1234u | kCanEffFlag);
  EXPECT_EQ(f.len, 8);
  EXPECT_EQ(f.data[7], 8);
  EXPECT_EQ(make_frame(0x7, {}).len, 0);
}

TEST(CanFrameHelpers, FiltersFollowLinuxSemantics) {
  const CanFilter block = std_filter(0x200, 0x7F0);
  CanFrame f;
  f.can_id = 0x20A;
  EXPECT_TRUE(filter_accepts(&block, 1, f));
  f.can_id = 0x21A;
  EXPECT_FALSE(filter_accepts(&block, 1, f));
  f.can_id = 0x20A | kCanEffFlag;  // an extended id with the same bits does not pass
  EXPECT_FALSE(filter_accepts(&block, 1, f));
  f.can_id = 0x20A | kCanRtrFlag;
  EXPECT_FALSE(filter_accepts(&block, 1, f));
  f.can_id = kCanErrFlag | kCanErrProt;  // error frames always pass
  EXPECT_TRUE(filter_accepts(&block, 1, f));
  EXPECT_TRUE(filter_accepts(nullptr, 0, f));
}

TEST(ManualClock, NeverGoesBack) {
  ManualClock c(100);
  c.set(50);
  EXPECT_EQ(c.now_us(), 100);
  c.advance(25);
  c.advance(-10);
  EXPECT_EQ(c.now_us(), 125);
}

TEST(DeadlineWatchdog, ExpiresAfterItsTimeout) {
  DeadlineWatchdog w(20'000);
  EXPECT_TRUE(w.expired(0));  // never kicked
  w.kick(1000);
  EXPECT_FALSE(w.expired(21'000));
  EXPECT_TRUE(w.expired(21'001));
  EXPECT_EQ(w.timeout_us(), 20'000);
}

using Grabber = FrameBuffers<64>;

void grab(Grabber& g, std::uint8_t value, TimeUs t) {
  std::memset(g.grab_target(), value, 64);
  ASSERT_TRUE(g.complete_grab(t, 8, 8, 8));
}

TEST(FrameBuffers, NewestCompleteFrameWithItsExposureTime) {
  Grabber g;
  FrameView v;
  EXPECT_EQ(g.acquire_newest(v), HalStatus::empty);
  grab(g, 1, 100);
  grab(g, 2, 140);  // replaces frame 1 before vision took it
  ASSERT_EQ(g.acquire_newest(v), HalStatus::ok);
  EXPECT_EQ(v.pixels[0], 2);
  EXPECT_EQ(v.exposure_us, 140);
  EXPECT_EQ(v.sequence, 2u);
  EXPECT_EQ(v.width, 8);
  EXPECT_EQ(g.acquire_newest(v), HalStatus::empty);  // nothing new
  EXPECT_EQ(g.stats().overwritten, 1u);
}

TEST(FrameBuffers, GrabProcessAndSaveRotateWithoutWaiting) {
  Grabber g;
  FrameView p;
  FrameView s;
  grab(g, 1, 0);
  ASSERT_EQ(g.acquire_newest(p), HalStatus::ok);  // process frame 1
  grab(g, 2, 40);                                 // grabbed meanwhile
  EXPECT_TRUE(g.release_processed(true));         // frame 1 to the saver
  ASSERT_EQ(g.acquire_save(s), HalStatus::ok);
  EXPECT_EQ(s.pixels[0], 1);
  ASSERT_EQ(g.acquire_newest(p), HalStatus::ok);  // process frame 2 while 1 is being saved
  EXPECT_EQ(p.pixels[0], 2);
  // Three buffers are now grab / process / save: the grabber still has its own buffer.
  std::memset(g.grab_target(), 3, 64);
  EXPECT_NE(g.grab_target(), p.pixels);
  EXPECT_NE(g.grab_target(), s.pixels);
  // Completing frame 3 has nowhere to publish until processing or saving lets go: dropped.
  EXPECT_FALSE(g.complete_grab(80, 8, 8, 8));
  EXPECT_FALSE(g.release_processed(true));  // saver busy: refused, frame 2 freed
  EXPECT_TRUE(g.complete_grab(120, 8, 8, 8));
  ASSERT_EQ(g.acquire_newest(p), HalStatus::ok);
  EXPECT_EQ(p.pixels[0], 3);
  EXPECT_EQ(s.pixels[0], 1);  // the saver's image was never touched
  g.finish_save();
  EXPECT_EQ(g.acquire_save(s), HalStatus::empty);
  const FrameGrabberStats st = g.stats();
  EXPECT_EQ(st.dropped, 1u);
  EXPECT_EQ(st.saves_accepted, 1u);
  EXPECT_EQ(st.saves_refused, 1u);
}

TEST(FrameBuffers, RejectsFramesThatDoNotFit) {
  Grabber g;
  EXPECT_FALSE(g.complete_grab(0, 9, 8, 8));   // stride below width
  EXPECT_FALSE(g.complete_grab(0, 8, 9, 8));   // 72 bytes > 64
  EXPECT_EQ(g.stats().dropped, 2u);
}

TEST(FrameBuffers, ConcurrentGrabberProcessorAndSaverNeverShareABuffer) {
  static Grabber g;  // 192 bytes of pixels, static like on the board
  std::atomic<bool> stop{false};
  std::atomic<int> torn{0};
  std::thread grabber([&] {
    for (std::uint8_t k = 1; !stop.load(); ++k) {
      std::uint8_t* p = g.grab_target();
      for (int i = 0; i < 64; ++i) p[i] = k;
      g.complete_grab(k, 8, 8, 8);
    }
  });
  std::thread saver([&] {
    while (!stop.load()) {
      FrameView s;
      if (g.acquire_save(s) == HalStatus::ok) {
        for (int i = 1; i < 64; ++i) torn += s.pixels[i] != s.pixels[0];
        g.finish_save();
      }
    }
  });
  int frames = 0;
  for (long n = 0; frames < 500 && n < 200'000'000; ++n) {
    FrameView v;
    if (g.acquire_newest(v) != HalStatus::ok) continue;
    ++frames;
    for (int i = 1; i < 64; ++i) torn += v.pixels[i] != v.pixels[0];
    g.release_processed(n % 3 == 0);
  }
  stop.store(true);
  grabber.join();
  saver.join();
  EXPECT_EQ(torn.load(), 0);  // no buffer was written while being read
  EXPECT_GT(frames, 0);
}

TEST(FrameBuffers, AllocateNothing) {
  static Grabber g;
  FrameView v;
  EXPECT_NO_ALLOCATION(g.complete_grab(1, 8, 8, 8); g.acquire_newest(v); g.release_processed(true);
                       g.acquire_save(v); g.finish_save());
}

}  // namespace
