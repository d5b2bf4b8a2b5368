// Until-conditions and the sequencer: and/or semantics against a brute-force truth table,
// traded control through subtasks 1.3 → 1.7 → 1.8, abort/timeout priority, positions of the
// condition that fired.
#include <gtest/gtest.h>

#include "no_allocation.hpp"
#include "tff/sequencer.hpp"
#include "tff_test_util.hpp"

namespace visforce::tff {
namespace {

using test::parse_text;

std::string traded_program() {
  return test::read_text(test::program_path("subtask_1_3.task")) +
         test::read_text(test::program_path("subtask_1_7.task")) +
         test::read_text(test::program_path("subtask_1_8.task"));
}

TEST(Conditions, AndBindsTighterThanOr) {
  // "a and b or c and d" over all 16 truth assignments of four independent comparisons.
  auto parsed = parse_text(R"(SUBTASK c { task frame: fixed
    until x force > 0 N and y force > 0 N or z force > 0 N and θz force > 0 Nmm })");
  ASSERT_TRUE(parsed.ok) << parsed.error.message;
  const Condition& c = parsed.program->subtasks[0].until;
  ASSERT_EQ(c.count, 4);
  for (int bits = 0; bits < 16; ++bits) {
    TaskInputs in;
    const bool a = bits & 1, b = bits & 2, cc = bits & 4, d = bits & 8;
    in.W_tf << (a ? 1 : -1), (b ? 1 : -1), (cc ? 1 : -1), 0, 0, (d ? 1 : -1);
    const ConditionMatch m = evaluate(c, in, ConditionContext{});
    EXPECT_EQ(m.matched, (a && b) || (cc && d)) << bits;
    if (m.matched) {
      EXPECT_EQ(m.first, (a && b) ? 0 : 2);
      EXPECT_EQ(m.count, 2);
    }
  }
}

TEST(Conditions, ImpliedSubjectRangesAndStaleFeatures) {
  auto parsed = parse_text(test::read_text(test::program_path("subtask_1_3.task")));
  ASSERT_TRUE(parsed.ok);
  const Condition& c = parsed.program->subtasks[0].until;
  TaskInputs in;
  in.feature[index(Axis::thz)] = {0.05, true, 40'000};
  in.feature[index(Axis::y)] = {-0.4, true, 40'000};
  EXPECT_TRUE(evaluate(c, in, ConditionContext{}).matched);
  in.feature[index(Axis::thz)].value = 0.1;  // not < 0.1
  EXPECT_FALSE(evaluate(c, in, ConditionContext{}).matched);
  in.feature[index(Axis::thz)].value = -0.099;
  EXPECT_TRUE(evaluate(c, in, ConditionContext{}).matched);
  in.feature[index(Axis::y)].age_us = 500'000;  // stale: the comparison is false
  EXPECT_FALSE(evaluate(c, in, ConditionContext{}).matched);
  in.feature[index(Axis::y)].age_us = 0;
  in.feature[index(Axis::y)].valid = false;
  EXPECT_FALSE(evaluate(c, in, ConditionContext{}).matched);
}

TEST(Sequencer, TradedControlThroughSubtasks13To17To18) {
  const std::string text = traded_program();
  auto parsed = parse_text(text);
  ASSERT_TRUE(parsed.ok) << parsed.error.message;
  const Program& p = *parsed.program;
  ASSERT_EQ(p.subtask_count, 3);

  Sequencer seq;
  TaskInputs in;
  TimeUs t = 1'000'000;
  seq.start(p, in, t);
  EXPECT_EQ(seq.phase(), SequencerPhase::running);

  // 1.3: the camera is not aligned yet.
  in.feature[index(Axis::thz)] = {0.3, true, 40'000};
  in.feature[index(Axis::y)] = {2.0, true, 40'000};
  SequencerStep st = seq.step(p, in, t += 10'000);
  EXPECT_FALSE(st.transitioned);
  EXPECT_EQ(st.active, 0);
  // Aligned: 1.3 ends, 1.7 starts.
  in.feature[index(Axis::thz)].value = 0.02;
  in.feature[index(Axis::y)].value = 0.1;
  st = seq.step(p, in, t += 10'000);
  ASSERT_TRUE(st.transitioned);
  EXPECT_EQ(st.previous, 0);
  EXPECT_EQ(st.active, 1);
  EXPECT_EQ(st.fired.kind, ClauseKind::until);
  EXPECT_EQ(st.fired.first, 0);
  EXPECT_EQ(st.fired.count, 4);
  EXPECT_EQ(st.fired.pos.line, 9u);  // "until θz feature angle ..." in subtask_1_3.task
  EXPECT_EQ(st.fired.pos.column, 7u);
  EXPECT_EQ(st.fired.subject, Subject::feature_angle);
  EXPECT_EQ(st.fired.axis, Axis::thz);
  EXPECT_EQ(seq.entered_at(), t);

  // 1.7: approach until the contact force exceeds 15 N.
  in.W_tf[1] = 10.0;
  st = seq.step(p, in, t += 10'000);
  EXPECT_FALSE(st.transitioned);
  in.W_tf[1] = 16.0;
  st = seq.step(p, in, t += 10'000);
  ASSERT_TRUE(st.transitioned);
  EXPECT_EQ(st.active, 2);
  EXPECT_EQ(st.fired.subject, Subject::force);
  EXPECT_EQ(st.fired.pos.line, 10u + 9u);  // line 9 of subtask_1_7.task, after 1.3's 10 lines

  // 1.8: the camera positions over the contour; the last until ends the program.
  in.feature[index(Axis::y)].value = 0.05;
  st = seq.step(p, in, t += 10'000);
  ASSERT_TRUE(st.transitioned);
  EXPECT_EQ(st.phase, SequencerPhase::finished);
  EXPECT_EQ(st.active, 2);
  EXPECT_EQ(seq.last_fired().subtask, 2);
  // Once finished nothing changes.
  st = seq.step(p, in, t += 10'000);
  EXPECT_FALSE(st.transitioned);
  EXPECT_EQ(st.phase, SequencerPhase::finished);
}

TEST(Sequencer, OneTransitionPerStep) {
  auto parsed = parse_text(R"(SUBTASK a { task frame: fixed until time >= 0 s }
SUBTASK b { task frame: fixed until time >= 0 s }
SUBTASK c { task frame: fixed until time >= 0 s })");
  ASSERT_TRUE(parsed.ok);
  Sequencer seq;
  TaskInputs in;
  seq.start(*parsed.program, in, 0);
  for (int expected : {1, 2}) {
    const SequencerStep st = seq.step(*parsed.program, in, 0);
    EXPECT_TRUE(st.transitioned);
    EXPECT_EQ(st.active, expected);
  }
  EXPECT_EQ(seq.step(*parsed.program, in, 0).phase, SequencerPhase::finished);
}

TEST(Sequencer, RelativeDistanceAndTimeAreMeasuredFromTheSubtaskStart) {
  auto parsed = parse_text(R"(SUBTASK a { task frame: fixed x: velocity 10 mm/s
  until relative distance > 250 mm }
SUBTASK b { task frame: fixed until elapsed time > 2 s })");
  ASSERT_TRUE(parsed.ok);
  const Program& p = *parsed.program;
  Sequencer seq;
  TaskInputs in;
  in.path_length_mm = 1000.0;  // the path length before the program does not count
  seq.start(p, in, 5'000'000);
  in.path_length_mm = 1250.0;
  EXPECT_FALSE(seq.step(p, in, 30'000'000).transitioned);
  in.path_length_mm = 1250.5;
  EXPECT_TRUE(seq.step(p, in, 31'000'000).transitioned);
  EXPECT_FALSE(seq.step(p, in, 33'000'000).transitioned);  // 2 s in b: not > 2 s
  const SequencerStep st = seq.step(p, in, 33'000'001);
  EXPECT_TRUE(st.transitioned);
  EXPECT_EQ(st.phase, SequencerPhase::finished);
  EXPECT_EQ(st.fired.subject, Subject::elapsed_time);
}

TEST(Sequencer, AbortHasPriorityThenTimeoutThenUntil) {
  auto parsed = parse_text(R"(SUBTASK s {
  task frame: fixed
  y: force 20 N
  until y force > 15 N
  abort if y force > 60 N or time > 3 s
  timeout 2 s
})");
  ASSERT_TRUE(parsed.ok);
  const Program& p = *parsed.program;
  TaskInputs in;
  {
    Sequencer seq;
    seq.start(p, in, 0);
    in.W_tf[1] = 70.0;  // both the until and the abort clause hold: abort wins
    const SequencerStep st = seq.step(p, in, 10'000);
    EXPECT_EQ(st.phase, SequencerPhase::aborted);
    EXPECT_EQ(st.fired.kind, ClauseKind::abort);
    EXPECT_EQ(st.fired.pos.line, 5u);
    EXPECT_EQ(st.fired.pos.column, 12u);
    EXPECT_EQ(seq.step(p, in, 20'000).phase, SequencerPhase::aborted);
  }
  {
    Sequencer seq;
    seq.start(p, in, 0);
    in.W_tf[1] = 16.0;  // until holds, but the timeout has passed: timed out
    const SequencerStep st = seq.step(p, in, 2'000'000);
    EXPECT_EQ(st.phase, SequencerPhase::timed_out);
    EXPECT_EQ(st.fired.kind, ClauseKind::timeout);
    EXPECT_EQ(st.fired.pos.line, 1u);
  }
  {
    Sequencer seq;
    seq.start(p, in, 0);
    const SequencerStep st = seq.step(p, in, 1'999'999);
    EXPECT_EQ(st.phase, SequencerPhase::finished);
    EXPECT_EQ(st.fired.kind, ClauseKind::until);
  }
}

TEST(Sequencer, WithoutUntilASubtaskRunsUntilStopped) {
  auto parsed = parse_text("SUBTASK hold { task frame: fixed }");
  ASSERT_TRUE(parsed.ok);
  Sequencer seq;
  TaskInputs in;
  seq.start(*parsed.program, in, 0);
  for (TimeUs t = 0; t < 100'000'000; t += 10'000'000) {
    EXPECT_FALSE(seq.step(*parsed.program, in, t).transitioned);
  }
  EXPECT_EQ(seq.phase(), SequencerPhase::running);
}

TEST(Sequencer, EmptyProgramIsFinishedAtOnce) {
  Sequencer seq;
  TaskInputs in;
  auto p = std::make_unique<Program>();
  seq.start(*p, in, 0);
  EXPECT_EQ(seq.phase(), SequencerPhase::finished);
  EXPECT_EQ(seq.step(*p, in, 1).phase, SequencerPhase::finished);
}

TEST(Sequencer, StepDoesNotAllocate) {
  auto parsed = parse_text(traded_program());
  ASSERT_TRUE(parsed.ok);
  Sequencer seq;
  TaskInputs in;
  seq.start(*parsed.program, in, 0);
  SequencerStep st;
  EXPECT_NO_ALLOCATION(for (int i = 0; i < 100; ++i) st = seq.step(*parsed.program, in, i));
  EXPECT_EQ(st.phase, SequencerPhase::running);
}

}  // namespace
}  // namespace visforce::tff
