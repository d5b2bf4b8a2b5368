// Golden frames for every NETCANOEM opcode (bytes written out by hand from the facts file:
// id = base << 4 | opcode, big-endian fields, interleaved gauges, float32 matrix rows) and a table
// of malformed frames each decoder must reject with the right reason.
#include <gtest/gtest.h>

#include <cstring>
#include <initializer_list>
#include <limits>
#include <vector>

#include "schunk/protocol.hpp"

namespace {

using namespace visforce::hal;
using namespace visforce::hal::schunk;

constexpr std::uint8_t kBase = 0x20;


void expect_frame(const CanFrame& got, std::uint32_t id, std::initializer_list<std::uint8_t> bytes) {
  EXPECT_EQ(got.can_id, id);
  ASSERT_EQ(got.len, bytes.size());
  std::size_t i = 0;
  for (auto b : bytes) {
    EXPECT_EQ(got.data[i], b) << "byte " << i << " of id 0x" << std::hex << id;
    ++i;
  }
}

TEST(SchunkProtocol, IdentifierScheme) {
  EXPECT_EQ(can_id(0x20, Opcode::read_gauges), 0x200u);
  EXPECT_EQ(can_id(0x20, Opcode::read_firmware_version), 0x20Fu);
  EXPECT_EQ(can_id(0x7F, Opcode::set_bit_rate), 0x7FEu);
  EXPECT_EQ(can_id(0x05, Opcode::read_matrix_row), 0x052u);
  EXPECT_EQ(base_of(0x20Au), 0x20u);
  EXPECT_EQ(opcode_of(0x20Au), 0xAu);
  EXPECT_EQ(bit_rate_of_divisor(0), 2'000'000u);
  EXPECT_EQ(bit_rate_of_divisor(1), 1'000'000u);
  EXPECT_EQ(bit_rate_of_divisor(3), 500'000u);
  EXPECT_EQ(bit_rate_of_divisor(7), 250'000u);
}

TEST(SchunkProtocol, GoldenRequests) {
  expect_frame(request_read_gauges(kBase), 0x200, {});
  expect_frame(request_read_matrix_row(kBase, 3), 0x202, {0x03});
  expect_frame(request_read_serial(kBase), 0x205, {});
  expect_frame(request_set_active_calibration(kBase, 5), 0x206, {0x05});
  expect_frame(request_read_counts_per_unit(kBase), 0x207, {});
  expect_frame(request_read_unit_codes(kBase), 0x208, {});
  expect_frame(request_read_adc_voltage(kBase, AdcChannel::thermistor), 0x209, {0x02});
  expect_frame(request_read_adc_voltage(kBase, AdcChannel::ground), 0x209, {0x05});
  expect_frame(request_reset(kBase), 0x20C, {});
  expect_frame(request_set_base_id(kBase, 0x21), 0x20D, {0x21});
  expect_frame(request_set_bit_rate(kBase, 7), 0x20E, {0x07});
  expect_frame(request_read_firmware_version(kBase), 0x20F, {});
  expect_frame(request_read_gauges(0x7F), 0x7F0, {});
}

TEST(SchunkProtocol, GoldenGaugeReplyIsInterleaved) {
  GaugeReading r;
  r.status = 0x8001;
  r.gauges = {1, -2, 300, -400, 32767, -32768};
  const auto f = reply_gauges(kBase, r);
  // frame 0: status, SG0, SG2, SG4; frame 1: SG1, SG3, SG5 — all big-endian
  expect_frame(f[0], 0x200, {0x80, 0x01, 0x00, 0x01, 0x01, 0x2C, 0x7F, 0xFF});
  expect_frame(f[1], 0x201, {0xFF, 0xFE, 0xFE, 0x70, 0x80, 0x00});

  const auto a = decode_gauges_first(kBase, make_frame(0x200, {0x00, 0x40, 0xFF, 0x9C, 0x00, 0x64, 0x12, 0x34}));
  const auto b = decode_gauges_second(kBase, make_frame(0x201, {0x00, 0x0A, 0xFF, 0xF6, 0x43, 0x21}));
  ASSERT_TRUE(a.ok());
  ASSERT_TRUE(b.ok());
  const GaugeReading g = combine(*a, *b);
  EXPECT_EQ(g.status, 0x0040);
  EXPECT_EQ(g.gauges[0], -100);     // 0xFF9C
  EXPECT_EQ(g.gauges[1], 10);       // first of frame 1
  EXPECT_EQ(g.gauges[2], 100);      // 0x0064
  EXPECT_EQ(g.gauges[3], -10);      // 0xFFF6
  EXPECT_EQ(g.gauges[4], 0x1234);
  EXPECT_EQ(g.gauges[5], 0x4321);
}

TEST(SchunkProtocol, GoldenMatrixRow) {
  const float row[6] = {1.0f, -2.5f, 0.1f, 1.0e6f, -0.0f, 3.25f};
  const auto f = reply_matrix_row(kBase, row);
  expect_frame(f[0], 0x202, {0x3F, 0x80, 0x00, 0x00, 0xC0, 0x20, 0x00, 0x00});
  expect_frame(f[1], 0x203, {0x3D, 0xCC, 0xCC, 0xCD, 0x49, 0x74, 0x24, 0x00});
  expect_frame(f[2], 0x204, {0x80, 0x00, 0x00, 0x00, 0x40, 0x50, 0x00, 0x00});
  for (int part = 0; part < 3; ++part) {
    const auto m = decode_matrix_part(kBase, f[static_cast<std::size_t>(part)]);
    ASSERT_TRUE(m.ok());
    EXPECT_EQ(m->part, part);
    EXPECT_EQ(m->values[0], row[2 * part]);
    EXPECT_EQ(m->values[1], row[2 * part + 1]);
  }
}

TEST(SchunkProtocol, GoldenOtherReplies) {
  expect_frame(reply_serial(kBase, "FT45045A"), 0x205, {0x46, 0x54, 0x34, 0x35, 0x30, 0x34, 0x35, 0x41});
  expect_frame(reply_active_calibration(kBase, 5), 0x206, {0x05});
  expect_frame(reply_counts_per_unit(kBase, {1'000'000u, 0x01020304u}), 0x207,
               {0x00, 0x0F, 0x42, 0x40, 0x01, 0x02, 0x03, 0x04});
  expect_frame(reply_unit_codes(kBase, {2, 3}), 0x208, {0x02, 0x03});
  expect_frame(reply_adc_voltage(kBase, 0xABCD), 0x209, {0xAB, 0xCD});
  expect_frame(reply_set_base_id(kBase, 0x21), 0x20D, {0x21});
  expect_frame(reply_set_bit_rate(kBase, 7), 0x20E, {0x07});
  expect_frame(reply_firmware_version(kBase, {3, 4, 1017}), 0x20F, {0x03, 0x04, 0x03, 0xF9});

  EXPECT_STREQ(decode_serial(kBase, make_frame(0x205, {'A', 'B', 'C', '1', '2', 0, 0, 0}))->text, "ABC12");
  EXPECT_EQ(*decode_active_calibration(kBase, make_frame(0x206, {0x0F})), 15);
  const auto c = decode_counts_per_unit(kBase, make_frame(0x207, {0x00, 0x0F, 0x42, 0x40, 0x00, 0x00, 0x03, 0xE8}));
  ASSERT_TRUE(c.ok());
  EXPECT_EQ(c->force, 1'000'000u);
  EXPECT_EQ(c->torque, 1000u);
  const auto u = decode_unit_codes(kBase, make_frame(0x208, {0x01, 0x04}));
  ASSERT_TRUE(u.ok());
  EXPECT_EQ(u->force, 1);
  EXPECT_EQ(u->torque, 4);
  EXPECT_EQ(*decode_adc_voltage(kBase, make_frame(0x209, {0x12, 0x34})), 0x1234);
  EXPECT_EQ(*decode_set_base_id(kBase, make_frame(0x20D, {0x7F})), 0x7F);
  EXPECT_EQ(*decode_set_bit_rate(kBase, make_frame(0x20E, {0x03})), 3);
  const auto v = decode_firmware_version(kBase, make_frame(0x20F, {0x02, 0x11, 0x10, 0x01}));
  ASSERT_TRUE(v.ok());
  EXPECT_EQ(v->major, 2);
  EXPECT_EQ(v->minor, 0x11);
  EXPECT_EQ(v->build, 0x1001);
}

TEST(SchunkProtocol, RequestsDecodeAsTheSensorSeesThem) {
  const auto r = decode_request(kBase, request_read_matrix_row(kBase, 5));
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->opcode, Opcode::read_matrix_row);
  EXPECT_EQ(r->arg, 5);
  EXPECT_EQ(decode_request(kBase, make_frame(0x202, {6})).error(), DecodeError::bad_value);
  EXPECT_EQ(decode_request(kBase, make_frame(0x206, {16})).error(), DecodeError::bad_value);
  EXPECT_EQ(decode_request(kBase, make_frame(0x209, {1})).error(), DecodeError::bad_value);  // no ADC channel 1
  EXPECT_EQ(decode_request(kBase, make_frame(0x20D, {0x80})).error(), DecodeError::bad_value);
  EXPECT_EQ(decode_request(kBase, make_frame(0x200, {0})).error(), DecodeError::wrong_dlc);
  EXPECT_EQ(decode_request(kBase, make_frame(0x201, {})).error(), DecodeError::wrong_id);  // reply-only
  EXPECT_EQ(decode_request(kBase, make_frame(0x20A, {})).error(), DecodeError::wrong_id);  // unused opcode
  EXPECT_EQ(decode_request(kBase, make_frame(0x210, {})).error(), DecodeError::wrong_id);  // other sensor
}

TEST(SchunkProtocol, UnitConversions) {
  EXPECT_DOUBLE_EQ(newtons_per_force_unit(2), 1.0);
  EXPECT_DOUBLE_EQ(newtons_per_force_unit(1), 4.4482216152605);
  EXPECT_DOUBLE_EQ(newtons_per_force_unit(4), 1000.0);
  EXPECT_DOUBLE_EQ(newtons_per_force_unit(5), 9.80665);
  EXPECT_DOUBLE_EQ(newtons_per_force_unit(6), 0.00980665);
  EXPECT_NEAR(newtons_per_force_unit(3), 4448.2216152605, 1e-9);
  EXPECT_EQ(newtons_per_force_unit(0), 0.0);
  EXPECT_EQ(newtons_per_force_unit(7), 0.0);
  EXPECT_DOUBLE_EQ(newton_mm_per_torque_unit(3), 1000.0);  // N-m
  EXPECT_DOUBLE_EQ(newton_mm_per_torque_unit(4), 1.0);     // N-mm
  EXPECT_NEAR(newton_mm_per_torque_unit(1), 112.98482902761670, 1e-9);  // lbf-in
  EXPECT_NEAR(newton_mm_per_torque_unit(2), 1355.8179483314004, 1e-9);  // lbf-ft
  EXPECT_DOUBLE_EQ(newton_mm_per_torque_unit(5), 98.0665);  // kgf-cm
  EXPECT_DOUBLE_EQ(newton_mm_per_torque_unit(6), 1.0e6);    // kN-m
  EXPECT_EQ(newton_mm_per_torque_unit(9), 0.0);
}

TEST(SchunkProtocol, StatusBitNames) {
  EXPECT_STREQ(status_bit_name(0), "watchdog_reset");
  EXPECT_STREQ(status_bit_name(14), "can_bus_error");
  EXPECT_STREQ(status_bit_name(15), "any_error");
  EXPECT_STREQ(status_bit_name(9), "reserved");
  EXPECT_STREQ(status_bit_name(13), "reserved");
  EXPECT_EQ(kStatusDefinedBits & (1u << 9), 0u);
  EXPECT_EQ(kStatusDefinedBits & (1u << 10), 0u);
  EXPECT_EQ(kStatusDefinedBits & (1u << 13), 0u);
}

struct Malformed {
  const char* what;
  CanFrame frame;
  DecodeError expected;
};

CanFrame flagged(CanFrame f, std::uint32_t flags) {
  f.can_id |= flags;
  return f;
}

TEST(SchunkProtocol, MalformedFramesAreRejectedWithTheirReason) {
  const CanFrame good_a = make_frame(0x200, {0, 0, 0, 1, 0, 2, 0, 3});
  const CanFrame good_b = make_frame(0x201, {0, 1, 0, 2, 0, 3});
  CanFrame ext = good_a;
  ext.can_id = 0x200u | kCanEffFlag;
  const std::vector<Malformed> first = {
      {"7 bytes", make_frame(0x200, {0, 0, 0, 1, 0, 2, 0}), DecodeError::wrong_dlc},
      {"0 bytes (that is the request)", make_frame(0x200, {}), DecodeError::wrong_dlc},
      {"second frame's id", make_frame(0x201, {0, 0, 0, 1, 0, 2, 0, 3}), DecodeError::wrong_id},
      {"other sensor", make_frame(0x210, {0, 0, 0, 1, 0, 2, 0, 3}), DecodeError::wrong_id},
      {"29-bit id", ext, DecodeError::extended_id},
      {"remote frame", flagged(good_a, kCanRtrFlag), DecodeError::remote_frame},
      {"error frame", flagged(good_a, kCanErrFlag), DecodeError::error_frame},
  };
  for (const auto& m : first) EXPECT_EQ(decode_gauges_first(kBase, m.frame).error(), m.expected) << m.what;
  EXPECT_EQ(decode_gauges_second(kBase, make_frame(0x201, {0, 1, 0, 2, 0, 3, 0, 0})).error(), DecodeError::wrong_dlc);
  EXPECT_EQ(decode_gauges_second(kBase, good_a).error(), DecodeError::wrong_id);
  EXPECT_TRUE(decode_gauges_second(kBase, good_b).ok());

  EXPECT_EQ(decode_matrix_part(kBase, make_frame(0x205, {0, 0, 0, 0, 0, 0, 0, 0})).error(), DecodeError::wrong_id);
  EXPECT_EQ(decode_matrix_part(kBase, make_frame(0x203, {0, 0, 0, 0})).error(), DecodeError::wrong_dlc);
  EXPECT_EQ(decode_serial(kBase, make_frame(0x205, {'A', 'B', 0x07, 0, 0, 0, 0, 0})).error(), DecodeError::bad_value);
  EXPECT_EQ(decode_serial(kBase, make_frame(0x205, {'A'})).error(), DecodeError::wrong_dlc);
  EXPECT_EQ(decode_active_calibration(kBase, make_frame(0x206, {16})).error(), DecodeError::bad_value);
  EXPECT_EQ(decode_active_calibration(kBase, make_frame(0x206, {1, 2})).error(), DecodeError::wrong_dlc);
  EXPECT_EQ(decode_counts_per_unit(kBase, make_frame(0x207, {0, 0, 0, 0, 0, 0, 0, 1})).error(), DecodeError::bad_value);
  EXPECT_EQ(decode_counts_per_unit(kBase, make_frame(0x207, {0, 0, 0, 1})).error(), DecodeError::wrong_dlc);
  EXPECT_EQ(decode_unit_codes(kBase, make_frame(0x208, {0, 3})).error(), DecodeError::bad_value);
  EXPECT_EQ(decode_unit_codes(kBase, make_frame(0x208, {2, 7})).error(), DecodeError::bad_value);
  EXPECT_EQ(decode_unit_codes(kBase, make_frame(0x208, {2})).error(), DecodeError::wrong_dlc);
  EXPECT_EQ(decode_adc_voltage(kBase, make_frame(0x209, {1, 2, 3})).error(), DecodeError::wrong_dlc);
  EXPECT_EQ(decode_set_base_id(kBase, make_frame(0x20D, {0x80})).error(), DecodeError::bad_value);
  EXPECT_EQ(decode_set_bit_rate(kBase, make_frame(0x20E, {})).error(), DecodeError::wrong_dlc);
  EXPECT_EQ(decode_firmware_version(kBase, make_frame(0x20F, {3, 4, 1})).error(), DecodeError::wrong_dlc);
  EXPECT_EQ(decode_firmware_version(kBase, make_frame(0x21F, {3, 4, 0, 1})).error(), DecodeError::wrong_id);
}

TEST(SchunkProtocol, EveryErrorAndOpcodeHasAName) {
  for (int e = 0; e <= static_cast<int>(DecodeError::bad_value); ++e) {
    EXPECT_STRNE(to_string(static_cast<DecodeError>(e)), "unknown_decode_error");
  }
  for (int op : {0x0, 0x1, 0x2, 0x3, 0x4, 0x5, 0x6, 0x7, 0x8, 0x9, 0xC, 0xD, 0xE, 0xF}) {
    EXPECT_STRNE(to_string(static_cast<Opcode>(op)), "unknown_opcode");
  }
}

}  // namespace
