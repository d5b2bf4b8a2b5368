// The SCHUNK driver against the sensor node on the lockstep in-process bus: start-up, 10 000
// request/reply cycles without a single error, an independent decode of the same frames, and
// every injected fault kind ending in its named status within one cycle.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <vector>

#include "no_allocation.hpp"
#include "rig.hpp"

namespace {

using namespace visforce;
using namespace visforce::hal;
using namespace visforce::hal::schunk;
using visforce::test::Rig;

Wrench wrench_at(int k) {
  // A slowly varying load inside the rated range (N, N·mm).
  const double s = 0.01 * k;
  Wrench w;
  w << 120.0 * std::sin(s), -80.0 * std::cos(0.7 * s), 200.0 + 150.0 * std::sin(0.3 * s),
      9000.0 * std::sin(0.5 * s), -12000.0 * std::cos(0.2 * s), 4000.0 * std::sin(1.3 * s);
  return w;
}

TEST(SchunkDriver, StartsUpAndReadsTheSensorDescription) {
  Rig rig;
  ASSERT_TRUE(rig.start());
  const SensorInfo& info = rig.driver.info();
  EXPECT_EQ(info.firmware.major, 3);
  EXPECT_EQ(info.firmware.minor, 4);
  EXPECT_EQ(info.firmware.build, 1017);
  EXPECT_STREQ(info.serial.text, "FT45045A");
  EXPECT_EQ(info.units.force, 2);
  EXPECT_EQ(info.units.torque, 3);
  EXPECT_EQ(info.counts.force, 1'000'000u);
  const auto& cal = rig.node.config().calibrations[0];
  for (int r = 0; r < 6; ++r) {
    for (int c = 0; c < 6; ++c) {
      EXPECT_EQ(info.matrix(r, c), static_cast<double>(cal.matrix[static_cast<std::size_t>(r)][static_cast<std::size_t>(c)]));
    }
  }
  EXPECT_EQ(info.adc[1], 21500);  // thermistor
  EXPECT_EQ(rig.driver.stats().faults(), 0u);
  EXPECT_EQ(rig.driver.stats().startup_retries, 0u);
}

TEST(SchunkDriver, TenThousandCyclesWithZeroErrors) {
  Rig rig;
  ASSERT_TRUE(rig.start());
  // Tare at zero load, then follow a varying load.
  rig.driver.request_bias(8);
  for (int i = 0; i < 10; ++i) rig.cycle();
  ASSERT_FALSE(rig.driver.bias_pending());
  const std::uint32_t samples0 = rig.driver.stats().samples;
  double worst_force = 0.0;
  double worst_torque = 0.0;
  for (int k = 0; k < 10'000; ++k) {
    // The request of the previous cycle is answered while the bus runs up to this cycle, so the
    // sample this cycle closes is the load set now.
    const Wrench w = wrench_at(k);
    rig.node.set_wrench(w);
    rig.cycle();
    const FtSample s = rig.driver.latest(rig.t - Rig::kPeriodUs);
    ASSERT_EQ(s.status, SchunkStatus::ok) << "cycle " << k << ": " << to_string(s.status);
    for (int i = 0; i < 3; ++i) worst_force = std::max(worst_force, std::fabs(s.W_fs(i) - w(i)));
    for (int i = 3; i < 6; ++i) worst_torque = std::max(worst_torque, std::fabs(s.W_fs(i) - w(i)));
    EXPECT_LT(s.age_us, Rig::kPeriodUs);
  }
  const DriverStats& st = rig.driver.stats();
  EXPECT_EQ(st.faults(), 0u);
  EXPECT_EQ(st.late_frames, 0u);
  EXPECT_EQ(st.foreign_frames, 0u);
  EXPECT_EQ(st.samples - samples0, 10'000u);
  EXPECT_EQ(rig.master.stats().tx_deadline_missed, 0u);
  // Quantisation: half a gauge count through G is at most 0.014 N and 1.4 N·mm here.
  EXPECT_LT(worst_force, 0.02);
  EXPECT_LT(worst_torque, 2.0);
}

// An independent decode: the frames on the wire are parsed here byte by byte and turned into a
// wrench with plain double arithmetic, then compared with what the driver reported.
TEST(SchunkDriver, DecodeEqualsAnIndependentDecodeOfTheSameFrames) {
  Rig rig;
  std::vector<CanFrame> wire;
  rig.bus.set_tap([&wire](const CanFrame& f, const posix::InProcessCanBus::Node&) { wire.push_back(f); });
  ASSERT_TRUE(rig.start());
  std::vector<FtSample> samples;
  for (int k = 0; k < 200; ++k) {
    rig.node.set_wrench(wrench_at(37 * k));
    const std::uint32_t before = rig.driver.stats().samples;
    rig.cycle();
    if (rig.driver.stats().samples != before) samples.push_back(rig.driver.latest(rig.t));
  }

  auto be16 = [](const std::uint8_t* p) { return static_cast<std::int16_t>((p[0] << 8) | p[1]); };
  auto be32 = [](const std::uint8_t* p) {
    return (std::uint32_t{p[0]} << 24) | (std::uint32_t{p[1]} << 16) | (std::uint32_t{p[2]} << 8) | p[3];
  };
  double C[6][6] = {};
  double cpf = 0, cpt = 0;
  int force_unit = 0, torque_unit = 0;
  int row = -1;
  std::vector<std::array<double, 6>> decoded;
  std::array<double, 6> sg{};
  bool have_first = false;
  for (const CanFrame& f : wire) {
    const std::uint32_t id = f.can_id;
    if (id == 0x202 && f.len == 1) row = f.data[0];  // request: which row follows
    if (id >= 0x202 && id <= 0x204 && f.len == 8) {
      const int part = static_cast<int>(id - 0x202);
      C[row][2 * part] = std::bit_cast<float>(be32(f.data));
      C[row][2 * part + 1] = std::bit_cast<float>(be32(f.data + 4));
    }
    if (id == 0x207 && f.len == 8) {
      cpf = be32(f.data);
      cpt = be32(f.data + 4);
    }
    if (id == 0x208 && f.len == 2) {
      force_unit = f.data[0];
      torque_unit = f.data[1];
    }
    if (id == 0x200 && f.len == 8) {
      sg[0] = be16(f.data + 2);
      sg[2] = be16(f.data + 4);
      sg[4] = be16(f.data + 6);
      have_first = true;
    }
    if (id == 0x201 && f.len == 6 && have_first) {
      sg[1] = be16(f.data);
      sg[3] = be16(f.data + 2);
      sg[5] = be16(f.data + 4);
      decoded.push_back(sg);
      have_first = false;
    }
  }
  ASSERT_EQ(force_unit, 2);   // N
  ASSERT_EQ(torque_unit, 3);  // N-m → ×1000 for N·mm
  // The first reply on the wire ended the start-up, before `samples` was collected.
  ASSERT_EQ(decoded.size(), samples.size() + 1);
  for (std::size_t k = 0; k < samples.size(); ++k) {
    for (int i = 0; i < 6; ++i) {
      double acc = 0.0;
      for (int j = 0; j < 6; ++j) acc += C[i][j] * decoded[k + 1][static_cast<std::size_t>(j)];
      const double expected = i < 3 ? acc / cpf : acc / cpt * 1000.0;
      EXPECT_NEAR(samples[k].W_fs_raw(i), expected, 1e-9 * (1.0 + std::fabs(expected))) << "sample " << k << " axis " << i;
    }
  }
}

TEST(SchunkDriver, BiasTaresTheGaugeOffsets) {
  Rig rig;
  ASSERT_TRUE(rig.start());
  rig.cycle();
  const FtSample before = rig.driver.latest(rig.t);
  EXPECT_GT(before.W_fs.head<3>().norm(), 1.0);  // the gauge offsets read as a load
  rig.driver.request_bias(4);
  for (int i = 0; i < 6; ++i) rig.cycle();
  const FtSample after = rig.driver.latest(rig.t - Rig::kPeriodUs);
  EXPECT_LT(after.W_fs.norm(), 1e-9);
  EXPECT_EQ(after.W_fs_raw, before.W_fs_raw);
  for (std::size_t i = 0; i < 6; ++i) EXPECT_EQ(rig.driver.bias_counts()[i], rig.node.config().gauge_offsets[i]);
}

TEST(SchunkDriver, SecondCalibrationInImperialUnitsGivesTheSameWrench) {
  DriverConfig dcfg;
  dcfg.calibration = 1;  // lbf, lbf-in
  Rig rig(dcfg);
  ASSERT_TRUE(rig.start());
  EXPECT_EQ(rig.driver.info().units.force, 1);
  EXPECT_EQ(rig.driver.info().units.torque, 1);
  rig.driver.request_bias(2);
  for (int i = 0; i < 4; ++i) rig.cycle();
  Wrench w;
  w << 100, -50, 300, 10000, -20000, 5000;
  rig.node.set_wrench(w);
  rig.cycle();
  rig.cycle();
  const FtSample s = rig.driver.latest(rig.t - Rig::kPeriodUs);
  ASSERT_EQ(s.status, SchunkStatus::ok);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(s.W_fs(i), w(i), 0.05);
  for (int i = 3; i < 6; ++i) EXPECT_NEAR(s.W_fs(i), w(i), 5.0);
}

TEST(SchunkDriver, CyclesAllocateNothing) {
  Rig rig;
  ASSERT_TRUE(rig.start());
  for (int k = 0; k < 50; ++k) {
    rig.run_until(rig.t);
    FtSample s;
    EXPECT_NO_ALLOCATION(rig.driver.cycle(rig.t); s = rig.driver.latest(rig.t));
    EXPECT_EQ(s.status, SchunkStatus::ok);
    rig.t += Rig::kPeriodUs;
  }
}

// ---- faults: each ends in its named status within one cycle, and the next cycle is clean ----

struct FaultCase {
  const char* name;
  std::function<void(Rig&)> inject;
  SchunkStatus expected;
};

class SchunkDriverFault : public ::testing::TestWithParam<FaultCase> {};

TEST_P(SchunkDriverFault, EndsInItsNamedStatusWithinOneCycle) {
  const FaultCase& fc = GetParam();
  Rig rig;
  ASSERT_TRUE(rig.start());
  for (int i = 0; i < 5; ++i) rig.cycle();
  ASSERT_EQ(rig.driver.status(), SchunkStatus::ok);
  fc.inject(rig);  // the pending request is answered (or not) while the bus runs to the next cycle
  rig.cycle();     // which closes it
  EXPECT_EQ(rig.driver.status(), fc.expected) << fc.name << ": got " << to_string(rig.driver.status());
  EXPECT_EQ(rig.driver.latest(rig.t).status, fc.expected);
  EXPECT_FALSE(rig.driver.latest(rig.t).valid());
}

Wrench over_range() {
  Wrench w = Wrench::Zero();
  w(2) = 480.0;  // beyond 450 N, gauges still inside the rail
  return w;
}

INSTANTIATE_TEST_SUITE_P(
    NodeFaults, SchunkDriverFault,
    ::testing::Values(
        FaultCase{"drop", [](Rig& r) { r.node.faults().drop = 1; }, SchunkStatus::reply_timeout},
        FaultCase{"delay", [](Rig& r) { r.node.faults().delay = 1; r.node.faults().delay_us = 7000; },
                  SchunkStatus::reply_timeout},
        FaultCase{"corrupt", [](Rig& r) { r.node.faults().corrupt = 1; }, SchunkStatus::bus_error},
        FaultCase{"wrong_id", [](Rig& r) { r.node.faults().wrong_id = 1; }, SchunkStatus::unexpected_id},
        FaultCase{"wrong_dlc", [](Rig& r) { r.node.faults().wrong_dlc = 1; }, SchunkStatus::wrong_dlc},
        FaultCase{"swap_order", [](Rig& r) { r.node.faults().swap_order = 1; }, SchunkStatus::out_of_order},
        FaultCase{"partial", [](Rig& r) { r.node.faults().partial = 1; }, SchunkStatus::partial_reply},
        FaultCase{"status_bits", [](Rig& r) { r.node.faults().status_bits = kStatusSupplyTooLow; },
                  SchunkStatus::sensor_error},
        FaultCase{"stuck_gauge_at_rail", [](Rig& r) { r.node.faults().stuck_gauge = 3; }, SchunkStatus::saturated},
        FaultCase{"over_range", [](Rig& r) { r.node.set_wrench(over_range()); }, SchunkStatus::saturated},
        FaultCase{"bus_corruption",
                  [](Rig& r) {
                    posix::CanFaultConfig f;
                    f.corrupt_rate = 1.0;
                    f.match_id = 0x201;
                    f.match_mask = 0x7FF;
                    r.bus.set_faults(f);
                  },
                  SchunkStatus::bus_error},
        FaultCase{"bus_drop",
                  [](Rig& r) {
                    posix::CanFaultConfig f;
                    f.drop_rate = 1.0;
                    f.match_id = 0x200;
                    f.match_mask = 0x7FE;
                    r.bus.set_faults(f);
                  },
                  SchunkStatus::reply_timeout},
        FaultCase{"bus_off", [](Rig& r) { r.bus.force_bus_off(r.master, 0); }, SchunkStatus::bus_off},
        FaultCase{"tx_failed", [](Rig& r) { r.tamper.fail_sends = true; }, SchunkStatus::tx_failed}),
    [](const ::testing::TestParamInfo<FaultCase>& p) { return std::string(p.param.name); });

TEST(SchunkDriver, RecoversOnTheCycleAfterAOneShotFault) {
  Rig rig;
  ASSERT_TRUE(rig.start());
  for (int i = 0; i < 3; ++i) rig.cycle();
  rig.node.faults().drop = 1;
  rig.cycle();
  EXPECT_EQ(rig.driver.status(), SchunkStatus::reply_timeout);
  const FtSample stale = rig.driver.latest(rig.t);
  EXPECT_GT(stale.age_us, Rig::kPeriodUs);  // the old wrench is kept, and its age says so
  rig.cycle();
  EXPECT_EQ(rig.driver.status(), SchunkStatus::ok);
  EXPECT_EQ(rig.driver.stats().reply_timeouts, 1u);
}

TEST(SchunkDriver, LateReplyIsNeverTakenAsFresh) {
  Rig rig;
  ASSERT_TRUE(rig.start());
  rig.cycle();
  rig.node.faults().delay = 1;
  rig.node.faults().delay_us = 7000;  // after the 5 ms deadline, before the next request
  rig.cycle();
  EXPECT_EQ(rig.driver.status(), SchunkStatus::reply_timeout);
  rig.cycle();
  EXPECT_EQ(rig.driver.status(), SchunkStatus::ok);
  EXPECT_EQ(rig.driver.stats().late_frames, 2u);  // both frames of the late reply, discarded
}

TEST(SchunkDriver, SampleTurnsStaleWhenNotRefreshed) {
  Rig rig;
  ASSERT_TRUE(rig.start());
  rig.cycle();
  rig.cycle();
  const TimeUs stamp = rig.driver.latest(rig.t).stamp_us;
  EXPECT_EQ(rig.driver.latest(stamp + 15'000).status, SchunkStatus::ok);
  const FtSample s = rig.driver.latest(stamp + 15'001);
  EXPECT_EQ(s.status, SchunkStatus::stale);
  EXPECT_EQ(s.age_us, 15'001);
}

TEST(SchunkDriver, StuckGaugeIsFoundWhenOthersMove) {
  DriverConfig dcfg;
  dcfg.stuck_gauge_cycles = 20;
  Rig rig(dcfg);
  std::uint64_t state = 7;
  rig.node.set_gauge_noise([&state](TimeUs, std::array<double, 6>& g) {
    for (double& v : g) {
      state = state * 6364136223846793005ull + 1442695040888963407ull;
      v += static_cast<double>(static_cast<int>((state >> 33) % 41) - 20);  // ±20 counts
    }
  });
  ASSERT_TRUE(rig.start());
  for (int i = 0; i < 40; ++i) {
    rig.cycle();
    ASSERT_EQ(rig.driver.status(), SchunkStatus::ok) << i;
  }
  rig.node.faults().stuck_gauge = 2;
  rig.node.faults().stuck_value = 1234;
  int cycles = 0;
  while (rig.driver.status() != SchunkStatus::gauge_stuck && cycles < 40) {
    rig.cycle();
    ++cycles;
  }
  EXPECT_EQ(rig.driver.status(), SchunkStatus::gauge_stuck);
  EXPECT_LE(cycles, 23);  // the window (20 unchanged readings) plus the reply latency
}

TEST(SchunkDriver, CanBusErrorBitResetsTheSensorAndStartsAgain) {
  Rig rig;
  ASSERT_TRUE(rig.start());
  rig.node.faults().status_bits = kStatusCanBusError;
  rig.cycle();
  EXPECT_EQ(rig.driver.status(), SchunkStatus::sensor_error);
  EXPECT_EQ(rig.driver.latest(rig.t).gauges.status, kStatusCanBusError | kStatusAnyError);
  rig.node.faults().status_bits = 0;
  rig.cycle();
  EXPECT_EQ(rig.driver.status(), SchunkStatus::sensor_reset);
  EXPECT_EQ(rig.node.stats().resets, 1u);
  for (int i = 0; i < 60 && rig.driver.status() != SchunkStatus::ok; ++i) rig.cycle();
  EXPECT_EQ(rig.driver.status(), SchunkStatus::ok);
  EXPECT_EQ(rig.driver.stats().resets, 1u);
}

// ---- start-up faults ----

TEST(SchunkDriver, StartupTimesOutAfterItsRetries) {
  Rig rig;
  rig.tamper.on_receive = [](CanFrame& f) { return f.can_id != 0x20F; };  // swallow firmware replies
  rig.run_until(0);
  rig.driver.start(0);
  for (int i = 0; i < 20; ++i) rig.cycle();
  EXPECT_EQ(rig.driver.status(), SchunkStatus::startup_timeout);
  EXPECT_EQ(rig.driver.startup_step(), StartupStep::firmware_version);
  EXPECT_EQ(rig.driver.stats().startup_retries, 3u);
}

struct StartupCase {
  const char* name;
  std::function<bool(CanFrame&)> tamper;
  SchunkStatus expected;
  StartupStep step;
};

class SchunkDriverStartup : public ::testing::TestWithParam<StartupCase> {};

TEST_P(SchunkDriverStartup, FailsWithItsNamedStatus) {
  const StartupCase& sc = GetParam();
  Rig rig;
  rig.tamper.on_receive = sc.tamper;
  EXPECT_FALSE(rig.start(40));
  EXPECT_EQ(rig.driver.status(), sc.expected) << to_string(rig.driver.status());
  EXPECT_EQ(rig.driver.startup_step(), sc.step);
}

INSTANTIATE_TEST_SUITE_P(
    Startup, SchunkDriverStartup,
    ::testing::Values(
        StartupCase{"calibration_echo_mismatch",
                    [](CanFrame& f) {
                      if (f.can_id == 0x206) f.data[0] = 3;
                      return true;
                    },
                    SchunkStatus::calibration_rejected, StartupStep::set_calibration},
        StartupCase{"unknown_unit_code",
                    [](CanFrame& f) {
                      if (f.can_id == 0x208) f.data[1] = 9;
                      return true;
                    },
                    SchunkStatus::unsupported_units, StartupStep::unit_codes},
        StartupCase{"zero_counts",
                    [](CanFrame& f) {
                      if (f.can_id == 0x207) f.data[0] = f.data[1] = f.data[2] = f.data[3] = 0;
                      return true;
                    },
                    SchunkStatus::invalid_calibration, StartupStep::counts_per_unit},
        StartupCase{"nan_in_matrix",
                    [](CanFrame& f) {
                      if (f.can_id == 0x203) {
                        f.data[0] = 0x7F;
                        f.data[1] = 0xC0;
                        f.data[2] = 0;
                        f.data[3] = 0;
                      }
                      return true;
                    },
                    SchunkStatus::invalid_calibration, StartupStep::matrix_rows}),
    [](const ::testing::TestParamInfo<StartupCase>& p) { return std::string(p.param.name); });

TEST(SchunkDriver, StartupSurvivesALostReplyByRetrying) {
  Rig rig;
  int swallowed = 0;
  rig.tamper.on_receive = [&swallowed](CanFrame& f) {
    if (f.can_id == 0x203 && swallowed == 0) {
      ++swallowed;
      return false;
    }
    return true;
  };
  ASSERT_TRUE(rig.start());
  EXPECT_EQ(rig.driver.stats().startup_retries, 1u);
  EXPECT_EQ(rig.driver.status(), SchunkStatus::ok);
}

TEST(SchunkDriver, EveryStatusHasAName) {
  for (int s = 0; s <= static_cast<int>(SchunkStatus::stale); ++s) {
    EXPECT_STRNE(to_string(static_cast<SchunkStatus>(s)), "unknown_schunk_status");
  }
  for (int s = 0; s <= static_cast<int>(StartupStep::done); ++s) {
    EXPECT_STRNE(to_string(static_cast<StartupStep>(s)), "unknown_startup_step");
  }
}

}  // namespace
