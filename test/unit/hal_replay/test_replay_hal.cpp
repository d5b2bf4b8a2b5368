// The recorded-I/O codec and the replay HAL (hal/replay): answers come from the recorded calls
// byte for byte, outputs are captured, and every way a replay can drift from its recording is
// counted rather than silently answered.
#include <gtest/gtest.h>

#include <cstring>
#include <vector>

#include "no_allocation.hpp"
#include "replay/io_format.hpp"
#include "replay/out_fields.hpp"
#include "replay/replay_hal.hpp"
#include "replay/replay_rig.hpp"
#include "skills/registry.hpp"

namespace {

using namespace visforce::hal;
using namespace visforce::hal::replay;

struct Bytes {
  std::vector<std::uint8_t> buf = std::vector<std::uint8_t>(1 << 16);
  ByteWriter w{buf.data(), buf.size()};
  void op(Op o) { w.u8(static_cast<std::uint8_t>(o)); }
};

struct Values {
  std::vector<std::pair<std::uint16_t, std::int64_t>> ints;
  std::vector<std::pair<std::uint16_t, double>> doubles;
};

Values decode(const OutputRecord& out) {
  Values v;
  ByteReader r(out.data(), out.size());
  EXPECT_EQ(r.u32(), kRecordMagic);
  r.u32();
  r.i64();
  const std::uint32_t n = r.u32();
  for (std::uint32_t i = 0; i < n; ++i) {
    const std::uint16_t f = r.u16();
    const std::uint8_t kind = r.u8();
    r.u8();
    if (kind == 0) {
      v.ints.emplace_back(f, r.i64());
    } else {
      v.doubles.emplace_back(f, r.f64());
    }
  }
  EXPECT_TRUE(r.at_end());
  return v;
}

TEST(ReplayCodec, CanFrameAndEncoderSampleRoundTrip) {
  Bytes b;
  CanFrame f = make_ext_frame(0x1234567, std::array<std::uint8_t, 3>{1, 2, 3}.data(), 3);
  f.timestamp_us = -42;
  put_frame(b.w, f);
  EncoderSample s;
  s.ticks = {1, -2, 3, -4, 5, 2147483647};
  s.stamp_us = 123456789012LL;
  put_encoder_sample(b.w, s);
  EXPECT_EQ(b.w.size(), 24u + 6u * 4u + 8u);
  ByteReader r(b.buf.data(), b.w.size());
  const CanFrame g = get_frame(r);
  EXPECT_TRUE(same_frame(f, g));
  EXPECT_EQ(g.timestamp_us, -42);
  const EncoderSample t = get_encoder_sample(r);
  EXPECT_EQ(t.ticks, s.ticks);
  EXPECT_EQ(t.stamp_us, s.stamp_us);
  EXPECT_TRUE(r.at_end());
  EXPECT_FALSE(r.underflow());
  EXPECT_EQ(r.u32(), 0u);  // past the end: zero and flagged
  EXPECT_TRUE(r.underflow());
}

TEST(ReplayCodec, FrameRowsArePackedFromAStridedView) {
  // A 3 × 2 image in rows of stride 5: only the 3 pixels of each row travel.
  const std::uint8_t pixels[10] = {1, 2, 3, 99, 99, 4, 5, 6, 99, 99};
  FrameView v;
  v.pixels = pixels;
  v.width = 3;
  v.height = 2;
  v.stride = 5;
  v.exposure_us = 7000;
  v.sequence = 9;
  Bytes b;
  put_frame_view(b.w, v);
  ByteReader r(b.buf.data(), b.w.size());
  const FrameView g = get_frame_view(r);
  ASSERT_NE(g.pixels, nullptr);
  EXPECT_EQ(g.stride, 3u);
  EXPECT_EQ(g.exposure_us, 7000);
  EXPECT_EQ(g.sequence, 9u);
  const std::uint8_t expect[6] = {1, 2, 3, 4, 5, 6};
  EXPECT_EQ(std::memcmp(g.pixels, expect, 6), 0);
}

TEST(ReplayHal, AnswersFromTheRecordingAndCapturesOutputs) {
  Bytes b;
  b.op(Op::clock_now);
  b.w.i64(5000);
  b.op(Op::encoders_read);
  b.w.u8(static_cast<std::uint8_t>(HalStatus::ok));
  EncoderSample s;
  s.ticks = {10, 20, 30, 40, 50, 60};
  s.stamp_us = 4999;
  put_encoder_sample(b.w, s);
  b.op(Op::can_receive);
  b.w.u8(static_cast<std::uint8_t>(HalStatus::ok));
  const CanFrame rx = make_frame(0x1B, {0xAA, 0xBB});
  put_frame(b.w, rx);
  b.op(Op::can_receive);
  b.w.u8(static_cast<std::uint8_t>(HalStatus::empty));
  b.op(Op::analog_write);
  for (int i = 0; i < 6; ++i) b.w.f64(0.0);
  b.w.u8(static_cast<std::uint8_t>(HalStatus::deadline_missed));
  b.op(Op::watchdog_kick);
  b.w.i64(5000);

  ReplayHal h;
  std::vector<std::uint8_t> out_buf(4096);
  OutputRecord out(out_buf.data(), out_buf.size());
  out.begin(1, 5000);
  h.cursor().begin(b.buf.data(), b.w.size(), 5000, &out);
  EncoderSample got{};
  CanFrame f1, f2;
  HalStatus enc = HalStatus::io_error, c1 = HalStatus::io_error, c2 = HalStatus::io_error, a = HalStatus::ok;
  visforce::TimeUs now = 0;
  const AnalogVolts volts{1.5, -2.0, 0.25, 0.0, 9.75, -10.0};
  EXPECT_NO_ALLOCATION({
    now = h.hal().clock.now_us();
    enc = h.hal().encoders.read(got);
    c1 = h.hal().can.receive(f1);
    c2 = h.hal().can.receive(f2);
    a = h.hal().analog_out.write(volts);
    h.hal().watchdog.kick(now);
  });
  EXPECT_EQ(h.cursor().end(), 0u);
  out.finish();
  EXPECT_EQ(now, 5000);
  EXPECT_EQ(enc, HalStatus::ok);
  EXPECT_EQ(got.ticks, s.ticks);
  EXPECT_EQ(got.stamp_us, 4999);
  EXPECT_EQ(c1, HalStatus::ok);
  EXPECT_TRUE(same_frame(f1, rx));
  EXPECT_EQ(c2, HalStatus::empty);
  EXPECT_EQ(a, HalStatus::deadline_missed);  // the recorded status, not the replay's own
  const Values v = decode(out);
  ASSERT_EQ(v.doubles.size(), 6u);
  for (int i = 0; i < 6; ++i) {
    EXPECT_EQ(v.doubles[i].first, static_cast<std::uint16_t>(OutField::analog_volts));
    EXPECT_EQ(v.doubles[i].second, volts[i]);  // what the partition wrote
  }
  ASSERT_EQ(v.ints.size(), 1u);
  EXPECT_EQ(v.ints[0].first, static_cast<std::uint16_t>(OutField::watchdog_kick));
  EXPECT_EQ(v.ints[0].second, 5000);
}

TEST(ReplayHal, AnotherCallThanRecordedIsAMismatchWithNeutralAnswers) {
  Bytes b;
  b.op(Op::clock_now);
  b.w.i64(777);
  b.op(Op::can_state);
  b.w.u8(static_cast<std::uint8_t>(CanBusState::error_active));
  ReplayHal h;
  h.cursor().begin(b.buf.data(), b.w.size(), 1234, nullptr);
  EncoderSample s{};
  EXPECT_EQ(h.hal().encoders.read(s), HalStatus::io_error);  // recorded: clock_now
  EXPECT_EQ(h.hal().clock.now_us(), 1234);                   // poisoned: the step's time
  EXPECT_EQ(h.cursor().first_recorded(), Op::clock_now);
  EXPECT_EQ(h.cursor().first_called(), Op::encoders_read);
  EXPECT_EQ(h.cursor().end(), 1u);
}

TEST(ReplayHal, RecordedCallsLeftOverAtTheEndAreAMismatch) {
  Bytes b;
  b.op(Op::clock_now);
  b.w.i64(1);
  b.op(Op::clock_now);
  b.w.i64(2);
  ReplayHal h;
  h.cursor().begin(b.buf.data(), b.w.size(), 0, nullptr);
  EXPECT_EQ(h.hal().clock.now_us(), 1);
  EXPECT_EQ(h.cursor().end(), 1u);
  h.cursor().begin(b.buf.data(), b.w.size(), 0, nullptr);
  EXPECT_EQ(h.hal().clock.now_us(), 1);
  EXPECT_EQ(h.hal().clock.now_us(), 2);
  EXPECT_EQ(h.cursor().end(), 0u);
}

/// A MemorySource that owns its bytes.
class VectorSource final : public ReplaySource {
 public:
  explicit VectorSource(std::vector<std::uint8_t> b) : b_(std::move(b)), src_(b_.data(), b_.size()) {}
  std::size_t read(void* dst, std::size_t n) override { return src_.read(dst, n); }

 private:
  std::vector<std::uint8_t> b_;
  MemorySource src_;
};

std::vector<std::uint8_t> group(std::uint32_t index, std::uint32_t payload_bytes, std::uint32_t magic = kGroupMagic) {
  std::vector<std::uint8_t> v(kGroupHeaderBytes + payload_bytes, 0x5A);
  GroupHeader h;
  h.magic = magic;
  h.index = index;
  h.t_us = 10000 * index;
  h.bytes = payload_bytes;
  ByteWriter w(v.data(), v.size());
  put_group_header(w, h);
  return v;
}

TEST(GroupStream, ReadsGroupsAndReportsTheirEnd) {
  std::vector<std::uint8_t> file = group(0, 3);
  const std::vector<std::uint8_t> g1 = group(1, 5);
  file.insert(file.end(), g1.begin(), g1.end());
  VectorSource src(file);
  std::uint8_t buf[16];
  GroupStream s(src, buf, sizeof buf);
  ASSERT_NE(s.peek(), nullptr);
  EXPECT_EQ(s.peek()->index, 0u);  // peeking twice reads once
  s.consume();
  ASSERT_NE(s.peek(), nullptr);
  EXPECT_EQ(s.peek()->t_us, 10000);
  EXPECT_EQ(s.peek()->bytes, 5u);
  EXPECT_EQ(s.payload()[4], 0x5A);
  s.consume();
  EXPECT_EQ(s.peek(), nullptr);
  EXPECT_EQ(s.error(), ReplayError::end_of_stream);
}

TEST(GroupStream, RefusesAGroupLargerThanItsBufferAndABadMagic) {
  VectorSource big(group(0, 17));
  std::uint8_t buf[16];
  GroupStream s(big, buf, sizeof buf);
  EXPECT_EQ(s.peek(), nullptr);
  EXPECT_EQ(s.error(), ReplayError::group_too_large);
  VectorSource bad(group(0, 1, 0x12345678u));
  GroupStream t(bad, buf, sizeof buf);
  EXPECT_EQ(t.peek(), nullptr);
  EXPECT_EQ(t.error(), ReplayError::bad_magic);
  std::vector<std::uint8_t> cut = group(0, 8);
  cut.resize(cut.size() - 2);
  VectorSource truncated(cut);
  GroupStream u(truncated, buf, sizeof buf);
  EXPECT_EQ(u.peek(), nullptr);
  EXPECT_EQ(u.error(), ReplayError::read_failed);
}

std::vector<std::uint8_t> setup_file(const SetupHeader& h) {
  std::vector<std::uint8_t> v(kSetupHeaderBytes);
  ByteWriter w(v.data(), v.size());
  put_setup_header(w, h);
  v.resize(v.size() + h.config_prefix_bytes + h.frame_origin_bytes + h.device_config_bytes + h.program_bytes +
               h.skill_parameters_bytes,
           0);
  return v;
}

TEST(LoadSetup, RefusesAnotherLayoutAndAcceptsItsOwn) {
  static ReplaySetup setup;
  SetupHeader h = local_setup_layout();
  h.program_bytes += 8;  // a build whose tff::Program is larger
  VectorSource other(setup_file(h));
  EXPECT_EQ(load_setup(other, setup), ReplayError::layout_mismatch);
  SetupHeader bad = local_setup_layout();
  bad.magic[0] = 'X';
  VectorSource not_setup(setup_file(bad));
  EXPECT_EQ(load_setup(not_setup, setup), ReplayError::bad_magic);
  // The same layout with all-zero blobs loads, and the program pointer is set to the copy.
  const visforce::skills::SkillParameters saved = visforce::skills::skill_parameters();
  VectorSource mine(setup_file(local_setup_layout()));
  EXPECT_EQ(load_setup(mine, setup), ReplayError::ok);
  EXPECT_EQ(setup.config.program, &setup.program);
  EXPECT_EQ(setup.program.subtask_count, 0);
  visforce::skills::skill_parameters() = saved;
}

TEST(OutputFile, HeaderListsEveryFieldName) {
  std::vector<std::uint8_t> buf(8192);
  const std::size_t n = write_output_header(buf.data(), buf.size());
  ASSERT_GT(n, 16u);
  EXPECT_EQ(std::memcmp(buf.data(), kOutputMagic, 8), 0);
  ByteReader r(buf.data() + 8, n - 8);
  EXPECT_EQ(r.u32(), kFormatVersion);
  const std::uint32_t fields = r.u32();
  EXPECT_EQ(fields, static_cast<std::uint32_t>(OutField::count));
  const char* names = reinterpret_cast<const char*>(buf.data() + 16);
  EXPECT_STREQ(names, "can_send_id");
  EXPECT_EQ(write_output_header(buf.data(), 20), 0u);  // too small: refused, not truncated
}

}  // namespace
