// The safety supervisor: every trip reason trips in the cycle its cause appears, stays latched,
// refuses a reset while the cause persists and accepts it once the cause is gone. Plus the
// order of the checks, the clamping of task limits, the vision policies, the timers and the
// stop response.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <string>

#include "no_allocation.hpp"
#include "safety/stop.hpp"
#include "safety/supervisor.hpp"

namespace visforce::safety {
namespace {

using hal::schunk::SchunkStatus;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

// A healthy cycle in the middle of contour following: 20 N of contact, moving at 25 mm/s, a
// fresh F/T sample (one cycle old) and a vision result 60 ms old.
SafetyInputs nominal(std::uint64_t cycle = 100) {
  SafetyInputs in;
  in.cycle = cycle;
  in.now_us = static_cast<TimeUs>(cycle) * 10'000;
  in.ft.sequence = 99;
  in.ft.status = SchunkStatus::ok;
  in.ft.stamp_us = in.now_us - 9'000;
  in.ft.age_us = 9'000;
  in.ft.W_fs_raw << 5, -20, 12, 300, -150, 20;
  in.ft.W_fs << 1, -19, 2, 250, -100, 10;
  in.W_tf << 1, 20, 0.5, 100, -50, 5;
  in.q << 0.3, 0.4, 1.0, -0.2, 0.6, 0.5;
  in.qdot << 0.05, -0.02, 0.03, 0.0, 0.01, -0.04;
  in.qdot_cmd << 0.05, -0.02, 0.03, 0.0, 0.01, -0.04;
  in.V_tf_cmd << 25, 0.3, 0, 0, 0, 0.05;
  in.vision.have = true;
  in.vision.age_us = 60'000;
  return in;
}

TaskLimits contour_following() {
  TaskLimits t;
  t.max_force_n = 80;
  t.max_torque_nmm = 8'000;
  t.max_linear_speed_mm_s = 60;
  t.max_angular_speed_rad_s = 0.4;
  t.vision.required = true;
  t.vision.max_age_us = 200'000;
  t.vision.action = VisionStaleAction::stop;
  t.contact.required = true;
  t.contact.min_force_n = 3;
  t.contact.lost_after_us = 150'000;
  return t;
}

class Supervisor : public ::testing::Test {
 protected:
  void SetUp() override { sup.set_task_limits(contour_following(), nominal().now_us); }
  SafetySupervisor sup;
};

TEST_F(Supervisor, NominalCyclesDoNotTripAndDoNotAllocate) {
  for (std::uint64_t k = 100; k < 200; ++k) {
    const SafetyInputs in = nominal(k);
    SafetyVerdict v;
    EXPECT_NO_ALLOCATION(v = sup.check(in));
    ASSERT_FALSE(v.tripped) << to_string(v.trip.reason) << " at cycle " << k;
    EXPECT_EQ(v.vision, VisionUse::use);
    EXPECT_EQ(v.speed_scale, 1.0);
    EXPECT_TRUE(v.in_contact);
  }
  EXPECT_EQ(sup.stats().checks, 100u);
  EXPECT_EQ(sup.stats().trips, 0u);
  EXPECT_FALSE(stop_command(sup.check(nominal(200))).zero_twist);
}

// One row per trip reason: how to cause it, and what it must record.
struct Case {
  const char* name;
  TripReason reason;
  std::function<void(SafetyInputs&)> cause;
  int axis;          // expected axis (-2: do not check)
  double value;      // expected value (NaN: do not check; inf: must be inf)
  double limit;      // expected limit (NaN: do not check)
};

const Case kCases[] = {
    {"watchdog", TripReason::watchdog, [](SafetyInputs& in) { in.watchdog_expired = true; }, -1, kNaN, kNaN},
    {"drive_stop", TripReason::drive_stop, [](SafetyInputs& in) { in.drives_tripped = true; }, -1, kNaN, kNaN},
    {"timing", TripReason::timing_overrun, [](SafetyInputs& in) { in.timing_safe_stop = true; }, -1, kNaN, kNaN},
    {"bus_off_port", TripReason::can_bus_off, [](SafetyInputs& in) { in.can_state = hal::CanBusState::bus_off; }, -1, kNaN, kNaN},
    {"bus_off_driver", TripReason::can_bus_off, [](SafetyInputs& in) { in.ft.status = SchunkStatus::bus_off; }, -1, kNaN, kNaN},
    {"encoder", TripReason::encoder_fault, [](SafetyInputs& in) { in.encoder_status = hal::HalStatus::io_error; }, -1, kNaN, kNaN},
    {"analog", TripReason::analog_fault, [](SafetyInputs& in) { in.analog_status = hal::HalStatus::deadline_missed; }, -1, kNaN, kNaN},
    {"nan_q", TripReason::non_finite, [](SafetyInputs& in) { in.q(3) = kNaN; }, 3, kNaN, 0.0},
    {"inf_qdot", TripReason::non_finite, [](SafetyInputs& in) { in.qdot(1) = -kInf; }, 1, -kInf, 0.0},
    {"nan_wrench", TripReason::non_finite, [](SafetyInputs& in) { in.W_tf(4) = kNaN; }, 4, kNaN, 0.0},
    {"nan_twist_cmd", TripReason::non_finite, [](SafetyInputs& in) { in.V_tf_cmd(0) = kNaN; }, 0, kNaN, 0.0},
    {"inf_qdot_cmd", TripReason::non_finite, [](SafetyInputs& in) { in.qdot_cmd(5) = kInf; }, 5, kInf, 0.0},
    {"nan_raw_ft", TripReason::non_finite, [](SafetyInputs& in) { in.ft.W_fs_raw(2) = kNaN; }, 2, kNaN, 0.0},
    {"saturated", TripReason::ft_sensor_fault,
     [](SafetyInputs& in) {
       in.ft.status = SchunkStatus::saturated;
       in.ft.saturated_axes = 0b000100;
       in.ft.W_fs_raw(2) = 470;
     },
     2, 470.0, kNaN},
    {"sensor_error", TripReason::ft_sensor_fault,
     [](SafetyInputs& in) {
       in.ft.status = SchunkStatus::sensor_error;
       in.ft.gauges.status = 0x0040;
     },
     -1, 64.0, kNaN},
    {"gauge_stuck", TripReason::ft_sensor_fault, [](SafetyInputs& in) { in.ft.status = SchunkStatus::gauge_stuck; }, -1, kNaN, kNaN},
    {"ft_old", TripReason::ft_sample_stale, [](SafetyInputs& in) { in.ft.age_us = 61'000; }, -1, 61'000.0, 60'000.0},
    {"ft_none", TripReason::ft_sample_stale,
     [](SafetyInputs& in) {
       in.ft.sequence = 0;
       in.ft.age_us = 0;
     },
     -1, kInf, 60'000.0},
    {"overload_force", TripReason::sensor_overload, [](SafetyInputs& in) { in.ft.W_fs_raw(1) = -401; }, 1, -401.0, 400.0},
    {"overload_torque", TripReason::sensor_overload, [](SafetyInputs& in) { in.ft.W_fs_raw(5) = 40'500; }, 5, 40'500.0, 40'000.0},
    {"force", TripReason::contact_force, [](SafetyInputs& in) { in.W_tf << 0, 60, 60, 0, 0, 0; }, -1, std::hypot(60.0, 60.0), 80.0},
    {"torque", TripReason::contact_torque, [](SafetyInputs& in) { in.W_tf.tail<3>() << 6'000, 0, 8'000; }, -1, 10'000.0, 8'000.0},
    {"joint_beyond_margin", TripReason::joint_position, [](SafetyInputs& in) { in.q(1) = 1.23; }, 1, 1.23, 1.22},
    {"joint_pushed_out", TripReason::joint_position,
     [](SafetyInputs& in) {
       in.q(0) = -2.61;  // 0.01 rad beyond -2.6, inside the 0.02 margin, commanded further out
       in.qdot_cmd(0) = -0.1;
     },
     0, -2.61, -2.6},
    {"joint_velocity_cmd", TripReason::joint_velocity, [](SafetyInputs& in) { in.qdot_cmd(2) = 1.01; }, 2, 1.01, 1.0},
    {"joint_velocity_measured", TripReason::joint_velocity, [](SafetyInputs& in) { in.qdot(4) = -1.3; }, 4, -1.3, 1.25},
    {"linear_speed", TripReason::task_speed_linear, [](SafetyInputs& in) { in.V_tf_cmd.head<3>() << 36, 48, 1; }, -1, std::sqrt(3601.0), 60.0},
    {"angular_speed", TripReason::task_speed_angular, [](SafetyInputs& in) { in.V_tf_cmd.tail<3>() << 0, 0.3, 0.4; }, -1, 0.5, 0.4},
    {"vision_old", TripReason::vision_stale, [](SafetyInputs& in) { in.vision.age_us = 200'001; }, -1, 200'001.0, 200'000.0},
    {"vision_none", TripReason::vision_stale, [](SafetyInputs& in) { in.vision.have = false; }, -1, kInf, 200'000.0},
};

class EveryReason : public ::testing::TestWithParam<Case> {};

TEST_P(EveryReason, TripsInTheSameCycleLatchesAndResetsOnlyWhenTheCauseIsGone) {
  const Case& c = GetParam();
  SafetySupervisor sup;
  sup.set_task_limits(contour_following(), nominal(100).now_us);
  ASSERT_FALSE(sup.check(nominal(100)).tripped);

  // The cause appears in cycle 101: the verdict of cycle 101 says stop.
  SafetyInputs bad = nominal(101);
  c.cause(bad);
  const SafetyVerdict v = sup.check(bad);
  ASSERT_TRUE(v.tripped);
  EXPECT_TRUE(v.new_trip);
  EXPECT_EQ(v.trip.reason, c.reason) << to_string(v.trip.reason);
  EXPECT_EQ(v.trip.cycle, 101u);
  EXPECT_EQ(v.trip.time_us, bad.now_us);
  EXPECT_STRNE(v.trip.what, "");
  if (c.axis != -2) {
    EXPECT_EQ(v.trip.axis, c.axis);
  }
  if (std::isinf(c.value)) {
    EXPECT_EQ(v.trip.value, c.value);
  } else if (!std::isnan(c.value)) {
    EXPECT_NEAR(v.trip.value, c.value, 1e-5);
  } else if (c.reason == TripReason::non_finite) {
    EXPECT_TRUE(std::isnan(v.trip.value));
  }
  if (!std::isnan(c.limit)) {
    EXPECT_NEAR(v.trip.limit, c.limit, 1e-12);
  }
  EXPECT_EQ(v.speed_scale, 0.0);
  const StopCommand stop = stop_command(v);
  EXPECT_TRUE(stop.zero_twist);
  EXPECT_TRUE(stop.trip_drives);
  EXPECT_NE(stop.drive_reason, hal::kuka361::StopReason::none);

  // Latched: the cause persists, then disappears; the first record stays.
  SafetyInputs still = nominal(102);
  c.cause(still);
  SafetyVerdict again = sup.check(still);
  EXPECT_TRUE(again.tripped);
  EXPECT_FALSE(again.new_trip);
  EXPECT_EQ(again.trip.cycle, 101u);
  again = sup.check(nominal(103));
  EXPECT_TRUE(again.tripped);
  EXPECT_EQ(again.trip.reason, c.reason);
  EXPECT_TRUE(stop_command(again).trip_drives);

  // A reset while the cause persists is refused and names it.
  SafetyInputs persisting = nominal(104);
  c.cause(persisting);
  const ResetResult refused = sup.reset(persisting);
  EXPECT_FALSE(refused.ok);
  EXPECT_EQ(refused.blocking.reason, c.reason);
  EXPECT_TRUE(sup.tripped());

  // Gone: the reset is accepted and the next cycle runs.
  EXPECT_TRUE(sup.reset(nominal(105)).ok);
  EXPECT_FALSE(sup.tripped());
  const SafetyVerdict after = sup.check(nominal(106));
  EXPECT_FALSE(after.tripped);
  EXPECT_FALSE(stop_command(after).zero_twist);
  EXPECT_EQ(sup.stats().trips, 1u);
  EXPECT_EQ(sup.stats().by_reason[static_cast<int>(c.reason)], 1u);
  EXPECT_EQ(sup.stats().refused_resets, 1u);
  EXPECT_EQ(sup.stats().resets, 1u);
}

INSTANTIATE_TEST_SUITE_P(Safety, EveryReason, ::testing::ValuesIn(kCases),
                         [](const ::testing::TestParamInfo<Case>& i) { return std::string(i.param.name); });

TEST(EveryReasonIsCovered, EachReasonHasANameAndACase) {
  bool covered[kTripReasonCount] = {};
  for (const Case& c : kCases) covered[static_cast<int>(c.reason)] = true;
  covered[static_cast<int>(TripReason::none)] = true;
  covered[static_cast<int>(TripReason::contact_lost)] = true;  // timer: ContactLost* below
  for (int r = 0; r < kTripReasonCount; ++r) {
    EXPECT_TRUE(covered[r]) << to_string(static_cast<TripReason>(r));
    EXPECT_STRNE(to_string(static_cast<TripReason>(r)), "unknown_trip_reason");
  }
}

// ---- timers ----

TEST_F(Supervisor, ContactLostTripsAfterTheSkillsTimeAndNotBefore) {
  // Contact disappears after cycle 100 (t = 1 s); 150 ms allowed.
  ASSERT_FALSE(sup.check(nominal(100)).tripped);
  for (std::uint64_t k = 101; k <= 115; ++k) {  // up to t = 1.15 s: exactly 150 ms without contact
    SafetyInputs in = nominal(k);
    in.W_tf.head<3>() << 0.5, 1.0, 0.0;  // 1.1 N < 3 N
    const SafetyVerdict v = sup.check(in);
    EXPECT_FALSE(v.in_contact);
    ASSERT_FALSE(v.tripped) << "cycle " << k;
  }
  SafetyInputs in = nominal(116);
  in.W_tf.head<3>().setZero();
  const SafetyVerdict v = sup.check(in);
  ASSERT_TRUE(v.tripped);
  EXPECT_EQ(v.trip.reason, TripReason::contact_lost);
  EXPECT_DOUBLE_EQ(v.trip.value, 160'000.0);
  EXPECT_DOUBLE_EQ(v.trip.limit, 150'000.0);
  // The contact timer restarts with the reset, so the reset is accepted without contact (the
  // skill re-establishes it, e.g. by a guarded approach), and trips again only 150 ms later.
  SafetyInputs no_contact = nominal(117);
  no_contact.W_tf.setZero();
  ASSERT_TRUE(sup.reset(no_contact).ok);
  no_contact = nominal(131);
  no_contact.W_tf.setZero();
  EXPECT_FALSE(sup.check(no_contact).tripped);
  no_contact = nominal(133);
  no_contact.W_tf.setZero();
  EXPECT_EQ(sup.check(no_contact).trip.reason, TripReason::contact_lost);
}

TEST_F(Supervisor, ContactLostRidesThroughShortLossesAndIgnoresTasksWithoutContact) {
  for (std::uint64_t k = 100; k < 400; ++k) {
    SafetyInputs in = nominal(k);
    if (k % 10 < 9) in.W_tf.head<3>().setZero();  // 90 ms without contact, then 10 ms with
    ASSERT_FALSE(sup.check(in).tripped) << k;
  }
  TaskLimits free_motion = contour_following();
  free_motion.contact.required = false;
  sup.set_task_limits(free_motion, nominal(400).now_us);
  for (std::uint64_t k = 400; k < 500; ++k) {
    SafetyInputs in = nominal(k);
    in.W_tf.setZero();
    ASSERT_FALSE(sup.check(in).tripped) << k;
  }
}

TEST_F(Supervisor, StaleVisionIsNotUsedAndHoldsOrSlowsAsTheSkillSays) {
  TaskLimits hold = contour_following();
  hold.vision.action = VisionStaleAction::hold;
  hold.vision.stop_age_us = 500'000;
  sup.set_task_limits(hold, nominal(100).now_us);
  SafetyInputs in = nominal(100);
  in.vision.age_us = 250'000;
  EXPECT_EQ(sup.judge_vision(in.vision), VisionUse::hold);
  SafetyVerdict v = sup.check(in);
  EXPECT_FALSE(v.tripped);
  EXPECT_EQ(v.vision, VisionUse::hold);
  EXPECT_EQ(v.speed_scale, 0.0);
  EXPECT_EQ(sup.stats().vision_not_used, 1u);

  // Still stale 500 ms later: hold may last stop_age_us (500 ms), then it trips.
  in = nominal(150);
  in.vision.age_us = 750'000;
  EXPECT_FALSE(sup.check(in).tripped);
  in = nominal(151);
  in.vision.age_us = 760'000;
  v = sup.check(in);
  ASSERT_TRUE(v.tripped);
  EXPECT_EQ(v.trip.reason, TripReason::vision_stale);
  EXPECT_DOUBLE_EQ(v.trip.value, 510'000.0);
  EXPECT_DOUBLE_EQ(v.trip.limit, 500'000.0);

  SafetySupervisor slow;
  TaskLimits s = contour_following();
  s.vision.action = VisionStaleAction::slow_down;
  s.vision.slow_scale = 0.3;
  slow.set_task_limits(s, 0);
  in = nominal(10);
  in.vision.age_us = 300'000;
  v = slow.check(in);
  EXPECT_FALSE(v.tripped);
  EXPECT_EQ(v.vision, VisionUse::slow_down);
  EXPECT_DOUBLE_EQ(v.speed_scale, 0.3);
  // Fresh again: used, full speed, and the stale timer starts from zero next time.
  in = nominal(11);
  v = slow.check(in);
  EXPECT_EQ(v.vision, VisionUse::use);
  EXPECT_EQ(v.speed_scale, 1.0);
}

TEST_F(Supervisor, VisionNotRequiredIsNeverJudged) {
  TaskLimits t = contour_following();
  t.vision.required = false;
  sup.set_task_limits(t, nominal(100).now_us);
  SafetyInputs in = nominal(100);
  in.vision.have = false;
  const SafetyVerdict v = sup.check(in);
  EXPECT_FALSE(v.tripped);
  EXPECT_EQ(v.vision, VisionUse::not_required);
  EXPECT_EQ(v.speed_scale, 1.0);
}

TEST_F(Supervisor, AnUntimedEndConditionOnVisionTripsWhenNothingIsMeasuredForTooLong) {
  // Found by the fault campaign: TASK 1's SUBTASK 1.8 waits for the camera to see the contour
  // within 0.1 mm, with no timeout; behind an occluder it waited until the run's time limit.
  TaskLimits t = contour_following();
  t.vision.action = VisionStaleAction::hold;
  t.vision.end_condition_reads_vision = true;
  t.vision.end_condition_blind_us = 5'000'000;
  sup.set_task_limits(t, nominal(100).now_us);
  SafetyInputs in = nominal(100);
  in.vision.measured_age_us = 5'000'000;  // results keep coming (fresh), none measured anything
  EXPECT_FALSE(sup.check(in).tripped);
  in = nominal(101);
  in.vision.measured_age_us = 5'010'000;
  const SafetyVerdict v = sup.check(in);
  ASSERT_TRUE(v.tripped);
  EXPECT_EQ(v.trip.reason, TripReason::vision_stale);
  EXPECT_DOUBLE_EQ(v.trip.value, 5'010'000.0);
  EXPECT_DOUBLE_EQ(v.trip.limit, 5'000'000.0);
  // Not for a subtask with a programmed timeout (the flag is off), nor with the limit at 0.
  for (const bool flag : {false, true}) {
    SafetySupervisor s;
    TaskLimits u = t;
    u.vision.end_condition_reads_vision = flag;
    u.vision.end_condition_blind_us = flag ? 0 : 5'000'000;
    s.set_task_limits(u, 0);
    SafetyInputs late = nominal(101);
    late.vision.measured_age_us = 60'000'000;
    EXPECT_FALSE(s.check(late).tripped) << flag;
  }
}

TEST_F(Supervisor, TheForceLimitsJudgeTheUnfilteredWrenchToo) {
  // The loop's low-pass lags a rising force: the unfiltered reading trips first.
  SafetyInputs in = nominal(100);
  in.W_tf_unfiltered << 60, 50, 0, 0, 0, 0;  // 78.1 N < 80 N
  EXPECT_FALSE(sup.check(in).tripped);
  in = nominal(101);
  in.W_tf_unfiltered << 60, 54, 0, 0, 0, 0;  // 80.7 N, while the filtered one shows 20 N
  SafetyVerdict v = sup.check(in);
  ASSERT_TRUE(v.tripped);
  EXPECT_EQ(v.trip.reason, TripReason::contact_force);
  EXPECT_NEAR(v.trip.value, std::hypot(60.0, 54.0), 1e-9);
  EXPECT_STREQ(v.trip.what, "|F_tf| N (unfiltered)");
  SafetySupervisor s;
  s.set_task_limits(contour_following(), 0);
  in = nominal(102);
  in.W_tf_unfiltered << 0, 0, 0, 0, 8'100, 0;  // 8 100 N·mm > 8 000 N·mm
  v = s.check(in);
  ASSERT_TRUE(v.tripped);
  EXPECT_EQ(v.trip.reason, TripReason::contact_torque);
}

// ---- F/T ride-through ----

TEST_F(Supervisor, LostForceRepliesRideThroughUntilTheSampleIsSixCyclesOld) {
  // Replies lost cycle after cycle: the sample held is one 10 ms cycle older each time. Up to
  // five lost ones (≈ 59 ms) ride through the 60 ms limit; the sixth trips.
  for (int lost = 1; lost <= 5; ++lost) {
    SafetyInputs in = nominal(100 + static_cast<std::uint64_t>(lost));
    in.ft.status = SchunkStatus::reply_timeout;
    in.ft.age_us = 9'000 + 10'000 * lost;
    EXPECT_FALSE(sup.check(in).tripped) << lost << " lost";
  }
  SafetyInputs in = nominal(106);
  in.ft.status = SchunkStatus::reply_timeout;
  in.ft.age_us = 69'000;
  const SafetyVerdict v = sup.check(in);
  ASSERT_TRUE(v.tripped);
  EXPECT_EQ(v.trip.reason, TripReason::ft_sample_stale);
  EXPECT_EQ(v.trip.limit, 60'000.0);
}

// ---- order, limits, configuration ----

TEST_F(Supervisor, TheFirstReasonInCheckOrderIsReported) {
  SafetyInputs in = nominal(101);
  in.W_tf << 0, 500, 0, 0, 0, 0;  // contact_force
  in.q(1) = 2.0;                 // joint_position
  in.ft.age_us = 70'000;         // ft_sample_stale (checked before both)
  EXPECT_EQ(sup.check(in).trip.reason, TripReason::ft_sample_stale);
}

TEST(SupervisorLimits, TaskLimitsAreClampedToTheCeilingsAndSanitised) {
  SafetySupervisor sup;
  TaskLimits t;
  t.max_force_n = 1'000;
  t.max_torque_nmm = 1e9;
  t.max_linear_speed_mm_s = 1'000;
  t.max_angular_speed_rad_s = kNaN;
  t.vision.slow_scale = 3.0;
  sup.set_task_limits(t, 0);
  EXPECT_EQ(sup.task_limits().max_force_n, kForceCeilingN);
  EXPECT_EQ(sup.task_limits().max_torque_nmm, kTorqueCeilingNmm);
  EXPECT_EQ(sup.task_limits().max_linear_speed_mm_s, 250.0);
  EXPECT_EQ(sup.task_limits().max_angular_speed_rad_s, 0.0);  // NaN: no rotation allowed
  EXPECT_EQ(sup.task_limits().vision.slow_scale, 1.0);
  EXPECT_LT(kForceCeilingN, 450.0);
  EXPECT_LT(kTorqueCeilingNmm, 45'000.0);

  // The ceiling holds even for a task that allows it all: 401 N trips.
  SafetyInputs in = nominal(5);
  in.W_tf << 0, 0, 401, 0, 0, 0;
  in.V_tf_cmd.tail<3>().setZero();
  const SafetyVerdict v = sup.check(in);
  EXPECT_EQ(v.trip.reason, TripReason::contact_force);
  EXPECT_EQ(v.trip.limit, kForceCeilingN);
}

TEST(SupervisorLimits, CeilingsCanBeLoweredButNotRaised) {
  SupervisorConfig c;
  c.force_ceiling_n = 1'000;
  c.torque_ceiling_nmm = 20'000;
  SafetySupervisor sup(c);
  EXPECT_EQ(sup.config().force_ceiling_n, kForceCeilingN);
  EXPECT_EQ(sup.config().torque_ceiling_nmm, 20'000.0);
  SafetyInputs in = nominal(5);
  in.ft.W_fs_raw(4) = 25'000;
  EXPECT_EQ(sup.check(in).trip.reason, TripReason::sensor_overload);
}

TEST(SupervisorLimits, AJointOutOfRangeMayMoveBackInside) {
  SafetySupervisor sup;
  SafetyInputs in = nominal(5);
  in.q(5) = 3.01;        // 0.01 beyond +3.0, inside the margin
  in.qdot_cmd(5) = -0.2; // moving back in
  in.qdot(5) = -0.2;
  EXPECT_FALSE(sup.check(in).tripped);
  in.qdot_cmd(5) = 0.0;  // standing still out there is allowed as well
  EXPECT_FALSE(sup.check(in).tripped);
}

TEST(SupervisorLimits, CommandsExactlyAtTheVelocityLimitPass) {
  SafetySupervisor sup;
  SafetyInputs in = nominal(5);
  in.qdot_cmd(0) = 1.0;
  in.qdot_cmd(1) = -1.0 * (1.0 + 1e-12);  // rounding of the uniform scaling
  EXPECT_FALSE(sup.check(in).tripped);
}

// ---- records and the stop response ----

TEST(TripRecordText, DescribesReasonCycleValueAndLimit) {
  TripRecord r;
  r.reason = TripReason::contact_force;
  r.what = "|F_tf| N";
  r.value = 412;
  r.limit = 150;
  r.cycle = 1234;
  r.time_us = 12'340'000;
  tff::FixedText<160> text;
  describe(r, text);
  EXPECT_STREQ(text.c_str(), "contact_force at cycle 1234 (t = 12.34 s): |F_tf| N = 412, limit 150");
  r.reason = TripReason::joint_position;
  r.what = "q rad";
  r.axis = 2;
  r.value = 2.05;
  r.limit = 2.02;
  text.clear();
  describe(r, text);
  EXPECT_STREQ(text.c_str(), "joint_position at cycle 1234 (t = 12.34 s): q rad[2] = 2.05, limit 2.02");
}

TEST(StopResponse, DriveReasonsMapToTheDriveLayersOwn) {
  using hal::kuka361::StopReason;
  EXPECT_EQ(drive_stop_reason(TripReason::watchdog), StopReason::watchdog_expired);
  EXPECT_EQ(drive_stop_reason(TripReason::joint_position), StopReason::joint_limit);
  EXPECT_EQ(drive_stop_reason(TripReason::encoder_fault), StopReason::encoder_error);
  EXPECT_EQ(drive_stop_reason(TripReason::analog_fault), StopReason::output_error);
  EXPECT_EQ(drive_stop_reason(TripReason::non_finite), StopReason::command_invalid);
  EXPECT_EQ(drive_stop_reason(TripReason::contact_force), StopReason::emergency_stop);
  EXPECT_EQ(drive_stop_reason(TripReason::none), StopReason::none);
  for (int r = 1; r < kTripReasonCount; ++r) {
    EXPECT_NE(drive_stop_reason(static_cast<TripReason>(r)), StopReason::none);
  }
  EXPECT_FALSE(stop_command(SafetyVerdict{}).trip_drives);
}

TEST(Names, EnumsHaveNames) {
  EXPECT_STREQ(to_string(VisionStaleAction::slow_down), "slow_down");
  EXPECT_STREQ(to_string(VisionUse::hold), "hold");
  EXPECT_STREQ(to_string(TripReason::ft_sample_stale), "ft_sample_stale");
}

}  // namespace
}  // namespace visforce::safety
