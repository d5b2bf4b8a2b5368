// Register-free parts of the STM32H743 board drivers: FDCAN bit timing, message RAM layout and
// register encodings, Rx/Tx element formats, time stamp extension, status decoding; AD5754R
// shift-register words and DAC codes. Expected values are worked out by hand from RM0433 and the
// AD5754R data sheet (see the comments), not from the code under test.
#include <gtest/gtest.h>

#include <cmath>

#include "board/stm32h743/ad5754r.hpp"
#include "board/stm32h743/fdcan_layout.hpp"

namespace {

using namespace visforce;
using namespace visforce::board::stm32h743;

TEST(FdcanBitTiming, OneMegabitFrom25MHz) {
  // 25 MHz / 1 Mbit/s = 25 quanta with prescaler 1; 75 % sample point: 18.75 -> 19 quanta before
  // it (sync + tseg1 = 19, tseg1 = 18), tseg2 = 6: sample point 76.0 %.
  const auto t = fdcan::compute_bit_timing(25'000'000, 1'000'000, 750);
  ASSERT_TRUE(t.ok());
  EXPECT_EQ(t.prescaler, 1u);
  EXPECT_EQ(t.tseg1, 18u);
  EXPECT_EQ(t.tseg2, 6u);
  EXPECT_EQ(t.sjw, 6u);
  EXPECT_EQ(t.sample_point_permille, 760u);
  // NBTP: NSJW = 5 (31:25), NBRP = 0 (24:16), NTSEG1 = 17 (15:8), NTSEG2 = 5 (6:0)
  EXPECT_EQ(fdcan::nbtp_value(t), (5u << 25) | (0u << 16) | (17u << 8) | 5u);
}

TEST(FdcanBitTiming, EveryResultIsExactAndWithinTheControllerLimits) {
  for (std::uint32_t clock : {25'000'000u, 40'000'000u, 80'000'000u, 64'000'000u, 100'000'000u}) {
    for (std::uint32_t rate : {1'000'000u, 500'000u, 250'000u, 125'000u}) {
      const std::uint32_t sp = fdcan::default_sample_point_permille(rate);
      const auto t = fdcan::compute_bit_timing(clock, rate, sp);
      ASSERT_TRUE(t.ok()) << clock << " " << rate;
      EXPECT_EQ(clock % (t.prescaler * t.quanta()), 0u);
      EXPECT_EQ(clock / (t.prescaler * t.quanta()), rate);  // exact bit rate
      EXPECT_GE(t.tseg1, 2u);
      EXPECT_LE(t.tseg1, 256u);
      EXPECT_GE(t.tseg2, 2u);
      EXPECT_LE(t.tseg2, 128u);
      EXPECT_LE(t.prescaler, 512u);
      const double actual = 1000.0 * (1.0 + t.tseg1) / t.quanta();
      EXPECT_NEAR(actual, sp, 25.0) << clock << " " << rate;  // within 2.5 %
    }
  }
  EXPECT_EQ(fdcan::default_sample_point_permille(1'000'000), 750u);
  EXPECT_EQ(fdcan::default_sample_point_permille(800'000), 800u);
  EXPECT_EQ(fdcan::default_sample_point_permille(250'000), 875u);
  // 25.5 MHz / 1 Mbit/s is not a whole number of quanta for any prescaler.
  EXPECT_FALSE(fdcan::compute_bit_timing(25'500'000, 1'000'000, 750).ok());
}

TEST(FdcanMessageRam, LayoutAndRegisterFields) {
  const auto l = fdcan::make_layout(0, 8, 4, 32, 8);
  ASSERT_TRUE(l.ok);
  // words: std filters 0..7, ext filters 8..15, Rx FIFO 16..143, Tx buffers 144..175
  EXPECT_EQ(l.std_filter_word, 0u);
  EXPECT_EQ(l.ext_filter_word, 8u);
  EXPECT_EQ(l.rx_fifo0_word, 16u);
  EXPECT_EQ(l.tx_buffer_word, 144u);
  EXPECT_EQ(l.end_word, 176u);
  EXPECT_EQ(l.sidfc(), (8u << 16) | (0u << 2));
  EXPECT_EQ(l.xidfc(), (4u << 16) | (8u << 2));
  EXPECT_EQ(l.rxf0c(), (32u << 16) | (16u << 2));
  EXPECT_EQ(l.txbc(), (8u << 16) | (144u << 2));
  EXPECT_EQ(l.rx_element_address(0), 0x4000AC00u + 4u * 16u);
  EXPECT_EQ(l.rx_element_address(31), 0x4000AC00u + 4u * (16u + 31u * 4u));
  EXPECT_EQ(l.tx_element_address(7), 0x4000AC00u + 4u * (144u + 28u));
  EXPECT_EQ(l.ext_filter_address(3), 0x4000AC00u + 4u * (8u + 6u));
  // A second controller after the first, and the limits of the 10 KiB RAM.
  const auto l2 = fdcan::make_layout(l.end_word, 8, 4, 32, 8);
  EXPECT_TRUE(l2.ok);
  EXPECT_GE(l2.std_filter_word, l.end_word);
  EXPECT_TRUE(fdcan::make_layout(0, 128, 64, 64, 32).ok);  // 128 + 128 + 256 + 128 = 640 words
  EXPECT_FALSE(fdcan::make_layout(2500, 8, 4, 32, 8).ok);  // beyond 2560 words
  EXPECT_FALSE(fdcan::make_layout(0, 8, 4, 65, 8).ok);
  EXPECT_FALSE(fdcan::make_layout(0, 8, 4, 32, 33).ok);
  EXPECT_FALSE(fdcan::make_layout(0, 8, 4, 0, 8).ok);
}

TEST(FdcanElements, FilterWords) {
  // SFT = 10, SFEC = 001, SFID1 = 0x200, SFID2 = 0x7F0
  EXPECT_EQ(fdcan::std_filter_element(0x200, 0x7F0), 0x8A0007F0u);
  EXPECT_EQ(fdcan::ext_filter_f0(0x1ABCDEF), 0x21ABCDEFu);
  EXPECT_EQ(fdcan::ext_filter_f1(0x1FFFFFFF), 0x9FFFFFFFu);
  EXPECT_EQ(fdcan::gfc_value(false, false, true), 0u);
  EXPECT_EQ(fdcan::gfc_value(true, false, false), (2u << 4) | (2u << 2) | 3u);
}

TEST(FdcanElements, RxAndTxFormats) {
  // Standard id 0x201 sits in R0 bits 28:18; DLC 6 in R1 19:16; time stamp 0xBEEF; data LE.
  const std::uint32_t rx[4] = {0x201u << 18, (6u << 16) | 0xBEEFu, 0x04030201u, 0x00000605u};
  const hal::CanFrame f = fdcan::decode_rx_element(rx);
  EXPECT_EQ(f.can_id, 0x201u);
  EXPECT_EQ(f.len, 6);
  EXPECT_EQ(f.data[0], 1);
  EXPECT_EQ(f.data[5], 6);
  EXPECT_EQ(fdcan::rx_timestamp(rx), 0xBEEF);
  // Extended remote frame: XTD bit 30, RTR bit 29; a CAN FD DLC of 15 reads as 8 bytes.
  const std::uint32_t rx2[4] = {(1u << 30) | (1u << 29) | 0x1ABCDEFu, 15u << 16, 0, 0};
  const hal::CanFrame g = fdcan::decode_rx_element(rx2);
  EXPECT_EQ(g.can_id, 0x1ABCDEFu | hal::kCanEffFlag | hal::kCanRtrFlag);
  EXPECT_EQ(g.len, 8);

  hal::CanFrame t;
  t.can_id = 0x123;
  t.len = 5;
  for (int i = 0; i < 5; ++i) t.data[i] = static_cast<std::uint8_t>(0x10 + i);
  std::uint32_t w[4];
  fdcan::encode_tx_element(t, 3, w);
  EXPECT_EQ(w[0], 0x123u << 18);
  EXPECT_EQ(w[1], (3u << 24) | (5u << 16));
  EXPECT_EQ(w[2], 0x13121110u);
  EXPECT_EQ(w[3], 0x00000014u);
  // Round trip through the Rx format (same T0/R0 and data layout).
  EXPECT_TRUE(hal::same_frame(fdcan::decode_rx_element(w), t));
  hal::CanFrame e;
  e.can_id = 0x1FFFFFFFu | hal::kCanEffFlag;
  e.len = 8;
  fdcan::encode_tx_element(e, 0, w);
  EXPECT_EQ(w[0], (1u << 30) | 0x1FFFFFFFu);
}

TEST(FdcanTimestamps, ExtendAcrossTheWrap) {
  // Counter at 0x0010 now (t = 1 000 000 µs); a frame stamped 0xFFF0 is 0x20 = 32 ticks old.
  EXPECT_EQ(fdcan::extend_timestamp(1'000'000, 0x0010, 0xFFF0, 1000), 1'000'000 - 32);
  EXPECT_EQ(fdcan::extend_timestamp(1'000'000, 500, 500, 4000), 1'000'000);
  EXPECT_EQ(fdcan::extend_timestamp(1'000'000, 1000, 750, 4000), 1'000'000 - 1000);  // 250 kbit/s
}

TEST(FdcanStatus, PsrAndEcr) {
  // ECR: TEC 7:0, REC 14:8, RP 15. PSR: LEC 2:0, EP 5, EW 6, BO 7.
  auto s = fdcan::decode_status(0x0u, (5u << 8) | 3u);
  EXPECT_EQ(s.state, hal::CanBusState::error_active);
  EXPECT_EQ(s.tec, 3);
  EXPECT_EQ(s.rec, 5);
  EXPECT_EQ(fdcan::decode_status(1u << 6, 100u).state, hal::CanBusState::error_warning);
  EXPECT_EQ(fdcan::decode_status(1u << 5, 130u).state, hal::CanBusState::error_passive);
  EXPECT_EQ(fdcan::decode_status(0u, 1u << 15).state, hal::CanBusState::error_passive);
  EXPECT_EQ(fdcan::decode_status((1u << 7) | (1u << 5), 255u).state, hal::CanBusState::bus_off);
  EXPECT_EQ(fdcan::decode_status(6u, 0).last_error_code, 6);  // CRC error
}

TEST(Ad5754r, ShiftRegisterWords) {
  using namespace ad5754r;
  // Output range, all channels, ±10 V: REG 001 (bits 21:19), A 100 (18:16), data 100.
  EXPECT_EQ(write_word(Reg::range, kChannelAll, kRangeBipolar10V), 0x0C0004u);
  // Power: REG 010, A 000, PU_REF | PU_A..D = 0x1F.
  EXPECT_EQ(write_word(Reg::power, 0, kPowerRef | 0xFu), 0x10001Fu);
  // DAC register of channel C (A = 010) with 0x8000.
  EXPECT_EQ(write_word(Reg::dac, 2, 0x8000), 0x028000u);
  // Control: load (A = 101) and settings (A = 001, TSD | clamp = 0b1100).
  EXPECT_EQ(write_word(Reg::control, kCtrlLoad, 0), 0x1D0000u);
  EXPECT_EQ(write_word(Reg::control, kCtrlSettings, kSettingsClampTsd), 0x19000Cu);
  EXPECT_EQ(write_word(Reg::dac, 0, 0x1FFFF) & 0xFFFFu, 0xFFFFu);  // data masked to 16 bits
}

TEST(Ad5754r, CodesForVolts) {
  using namespace ad5754r;
  // Offset binary: V = 20 V * D / 65536 - 10 V.
  EXPECT_EQ(code_for_volts(-10.0, Coding::offset_binary), 0x0000);
  EXPECT_EQ(code_for_volts(0.0, Coding::offset_binary), 0x8000);
  EXPECT_EQ(code_for_volts(10.0, Coding::offset_binary), 0xFFFF);  // clamps to +FS - 1 LSB
  EXPECT_EQ(code_for_volts(5.0, Coding::offset_binary), 0xC000);
  EXPECT_EQ(code_for_volts(-2.5, Coding::offset_binary), 0x6000);
  // Two's complement: 0 V is code 0, −10 V is 0x8000.
  EXPECT_EQ(code_for_volts(0.0, Coding::twos_complement), 0x0000);
  EXPECT_EQ(code_for_volts(-10.0, Coding::twos_complement), 0x8000);
  EXPECT_EQ(code_for_volts(5.0, Coding::twos_complement), 0x4000);
  EXPECT_EQ(code_for_volts(-12.0, Coding::twos_complement), 0x8000);
  EXPECT_EQ(code_for_volts(std::nan(""), Coding::twos_complement), 0x0000);
  const double lsb = 20.0 / 65536.0;
  for (double v = -9.99; v < 9.99; v += 0.0173) {
    EXPECT_NEAR(volts_for_code(code_for_volts(v)), v, lsb / 2 + 1e-12);
  }
  // Axis map: DAC 0 A-D = axes 1-4, DAC 1 A-B = axes 5-6.
  EXPECT_EQ(dac_of_axis(3), 0u);
  EXPECT_EQ(channel_of_axis(3), 3u);
  EXPECT_EQ(dac_of_axis(4), 1u);
  EXPECT_EQ(channel_of_axis(5), 1u);
}

}  // namespace
