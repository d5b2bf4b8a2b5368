// Golden tests: every program printed in the book (§4.5, §6.3) parses to the spec it means,
// written out here by hand from the book's text; the normalised print parses back to the same
// spec; the parser does not allocate.
#include <gtest/gtest.h>

#include <cstring>

#include "no_allocation.hpp"
#include "tff_test_util.hpp"

namespace visforce::tff {
namespace {

using test::parse_text;
using test::printed;
using test::program_path;
using test::read_text;

Comparison cmp(Subject s, Axis a, Comparator op, double v, Connective c = Connective::and_,
               bool in_camera = false) {
  Comparison r;
  r.connective = c;
  r.subject = s;
  r.axis = a;
  r.op = op;
  r.value = v;
  r.in_camera_frame = in_camera;
  return r;
}

Condition condition(std::initializer_list<Comparison> items) {
  Condition c;
  for (const Comparison& i : items) c.items[c.count++] = i;
  c.items[0].connective = Connective::first;
  return c;
}

Title title(const char* t) {
  Title r;
  EXPECT_TRUE(r.assign(t, std::strlen(t)));
  return r;
}

// A single-block program holding one subtask.
std::unique_ptr<Program> single(const SubtaskSpec& s) {
  auto p = std::make_unique<Program>();
  p->subtask_count = 1;
  p->subtasks[0] = s;
  p->task_count = 1;
  p->tasks[0].kind = s.kind;
  p->tasks[0].grouped = false;
  p->tasks[0].title = s.title;
  p->tasks[0].first = 0;
  p->tasks[0].count = 1;
  return p;
}

SubtaskSpec subtask_1_3() {
  SubtaskSpec s;
  s.kind = BlockKind::subtask;
  s.title = title("1.3");
  s.relation = TaskFrameRelation::fixed;
  s.direction(Axis::x) = velocity_direction(0);
  s.direction(Axis::y).type = ControlType::vision;
  s.direction(Axis::y).vision = {VisionFeature::distance, true, 0.0, 3.0};
  s.direction(Axis::z) = velocity_direction(0);
  s.direction(Axis::thx) = velocity_direction(0);
  s.direction(Axis::thy) = velocity_direction(0);
  s.direction(Axis::thz).type = ControlType::vision;
  s.direction(Axis::thz).vision = {VisionFeature::angle, true, 0.0, 3.0};
  s.until = condition({cmp(Subject::feature_angle, Axis::thz, Comparator::greater, -0.1),
                       cmp(Subject::feature_angle, Axis::thz, Comparator::less, 0.1),
                       cmp(Subject::feature_distance, Axis::y, Comparator::less, 0.5),
                       cmp(Subject::feature_distance, Axis::y, Comparator::greater, -0.5)});
  return s;
}

SubtaskSpec force_approach(const char* name, TaskFrameRelation rel, double force) {
  SubtaskSpec s;
  s.kind = BlockKind::subtask;
  s.title = title(name);
  s.relation = rel;
  for (Axis a : kAllAxes) s.direction(a) = velocity_direction(0);
  s.direction(Axis::y).type = ControlType::force;
  s.direction(Axis::y).force = {force, 4.0, 0.09};
  return s;
}

SubtaskSpec subtask_1_7() {
  SubtaskSpec s = force_approach("1.7", TaskFrameRelation::fixed, 20.0);
  s.until = condition({cmp(Subject::force, Axis::y, Comparator::greater, 15.0)});
  return s;
}

SubtaskSpec subtask_1_8() {
  SubtaskSpec s = force_approach("1.8", TaskFrameRelation::variable, 30.0);
  s.until = condition(
      {cmp(Subject::feature_distance, Axis::y, Comparator::less, 0.1, Connective::and_, true),
       cmp(Subject::feature_distance, Axis::y, Comparator::greater, -0.1, Connective::and_,
           true)});
  return s;
}

// Tasks 5b and 6a (§4.5.2) share their shape: x velocity, y and θz vision, z force, θx and θy
// zero torque, until 250 mm travelled.
SubtaskSpec edge_or_path_following(const char* name, TaskFrameRelation rel, double vx,
                                   bool in_camera_frame, double fz, bool thz_feedforward) {
  SubtaskSpec s;
  s.kind = BlockKind::task;
  s.title = title(name);
  s.relation = rel;
  s.direction(Axis::x) = velocity_direction(vx);
  s.direction(Axis::y).type = ControlType::vision;
  s.direction(Axis::y).vision = {VisionFeature::distance, in_camera_frame, 0.0, 3.0};
  s.direction(Axis::z).type = ControlType::force;
  s.direction(Axis::z).force = {fz, 4.0, 0.09};
  s.direction(Axis::thx).type = ControlType::force;
  s.direction(Axis::thx).force = {0.0, 4.0, 2.5e-7};
  s.direction(Axis::thy) = s.direction(Axis::thx);
  s.direction(Axis::thz).type = ControlType::vision;
  s.direction(Axis::thz).feedforward = thz_feedforward;
  s.direction(Axis::thz).vision = {VisionFeature::angle, in_camera_frame, 0.0, 3.0};
  s.until = condition({cmp(Subject::relative_distance, Axis::x, Comparator::greater, 250.0)});
  return s;
}

SubtaskSpec task_5b() {
  return edge_or_path_following("5b - 3D blade polishing \u2013 edge following",
                                TaskFrameRelation::fixed, 10, true, -15.0, false);
}

SubtaskSpec task_6a() {
  return edge_or_path_following("6a - 3D path on surface following", TaskFrameRelation::variable,
                                20, false, -10.0, true);
}

SubtaskSpec planar_contour_following() {
  SubtaskSpec s;
  s.kind = BlockKind::task;
  s.title = title("EXAMPLE: Planar contour following");
  s.relation = TaskFrameRelation::variable_visual_servoing;
  s.direction(Axis::x) = velocity_direction(25);
  s.direction(Axis::y).type = ControlType::force;
  s.direction(Axis::y).force = {30.0, 4.0, 0.09};
  s.direction(Axis::z) = velocity_direction(0);
  s.direction(Axis::thx) = velocity_direction(0);
  s.direction(Axis::thy) = velocity_direction(0);
  DirectionSpec& t = s.direction(Axis::thz);
  t.type = ControlType::tracking;
  t.feedforward = true;
  t.tracking.source = TrackingSource::velocities;
  t.tracking.gain = 2.0;
  t.tracking.min_speed = 5.0;
  t.tracking.min_force = 2.0;
  t.tracking.normal = Axis::y;   // the force direction
  t.tracking.tangent = Axis::x;  // the direction of motion
  s.until = condition({cmp(Subject::relative_distance, Axis::x, Comparator::greater, 550.0)});
  return s;
}

struct Golden {
  const char* file;
  SubtaskSpec (*expected)();
};

class BookProgram : public ::testing::TestWithParam<Golden> {};

TEST_P(BookProgram, ParsesToTheIntendedSpec) {
  const std::string text = read_text(program_path(GetParam().file));
  ASSERT_FALSE(text.empty());
  auto parsed = parse_text(text);
  ASSERT_TRUE(parsed.ok) << parsed.error.pos.line << ":" << parsed.error.pos.column << ": "
                         << parsed.error.message;
  auto expected = single(GetParam().expected());
  EXPECT_TRUE(*parsed.program == *expected) << "parsed:\n"
                                            << printed(*parsed.program) << "expected:\n"
                                            << printed(*expected);
}

TEST_P(BookProgram, NormalisedFormParsesBackToTheSameSpec) {
  auto parsed = parse_text(read_text(program_path(GetParam().file)));
  ASSERT_TRUE(parsed.ok);
  for (bool ascii : {false, true}) {
    const std::string text = printed(*parsed.program, ascii);
    auto again = parse_text(text);
    ASSERT_TRUE(again.ok) << again.error.pos.line << ":" << again.error.pos.column << ": "
                          << again.error.message << "\n" << text;
    EXPECT_TRUE(*again.program == *parsed.program) << text;
    EXPECT_EQ(printed(*again.program, ascii), text);
  }
}

TEST_P(BookProgram, ParsesWithoutAllocating) {
  const std::string text = read_text(program_path(GetParam().file));
  auto program = std::make_unique<Program>();
  ParseError err;
  bool ok = false;
  EXPECT_NO_ALLOCATION(ok = parse_program(text.data(), text.size(), *program, err));
  EXPECT_TRUE(ok);
}

INSTANTIATE_TEST_SUITE_P(
    Book, BookProgram,
    ::testing::Values(Golden{"subtask_1_3.task", subtask_1_3},
                      Golden{"subtask_1_7.task", subtask_1_7},
                      Golden{"subtask_1_8.task", subtask_1_8}, Golden{"task_5b.task", task_5b},
                      Golden{"task_6a.task", task_6a},
                      Golden{"planar_contour_following.task", planar_contour_following}),
    [](const ::testing::TestParamInfo<Golden>& param_info) {
      std::string n = param_info.param.file;
      return n.substr(0, n.find('.'));
    });

TEST(BookProgram, NormalisedTextOfSubtask13) {
  auto parsed = parse_text(read_text(program_path("subtask_1_3.task")));
  ASSERT_TRUE(parsed.ok);
  EXPECT_EQ(printed(*parsed.program),
            "SUBTASK 1.3 {\n"
            "  task frame: fixed\n"
            "  x velocity 0 mm/s\n"
            "  y feature distance in camera frame 0 mm gain 3/s\n"
            "  z velocity 0 mm/s\n"
            "  θx velocity 0 rad/s\n"
            "  θy velocity 0 rad/s\n"
            "  θz feature angle in camera frame 0 rad gain 3/s\n"
            "  until θz feature angle > -0.1 rad and θz feature angle < 0.1 rad and y feature "
            "distance < 0.5 mm and y feature distance > -0.5 mm\n"
            "}\n");
}

TEST(BookProgram, NormalisedTextOfThePlanarContourFollowingTask) {
  auto parsed = parse_text(read_text(program_path("planar_contour_following.task")));
  ASSERT_TRUE(parsed.ok);
  EXPECT_EQ(printed(*parsed.program, true),
            "TASK EXAMPLE: Planar contour following {\n"
            "  task frame: variable - visual servoing\n"
            "  x velocity 25 mm/s\n"
            "  y force 30 N gain 4/s compliance 0.09 mm/N\n"
            "  z velocity 0 mm/s\n"
            "  thx velocity 0 rad/s\n"
            "  thy velocity 0 rad/s\n"
            "  thz track on velocities gain 2/s min speed 5 mm/s with feedforward\n"
            "  until relative distance > 550 mm\n"
            "}\n");
}

TEST(BookProgram, SharedFormsAreClassified) {
  auto parsed = parse_text(read_text(program_path("planar_contour_following.task")));
  ASSERT_TRUE(parsed.ok);
  const SubtaskSpec& s = parsed.program->subtasks[0];
  EXPECT_STREQ(form_label(form_of(s.direction(Axis::thz)), Axis::thz), "p3");
  EXPECT_STREQ(form_label(form_of(s.direction(Axis::y)), Axis::y), "");
  auto p6a = parse_text(read_text(program_path("task_6a.task")));
  ASSERT_TRUE(p6a.ok);
  EXPECT_STREQ(form_label(form_of(p6a.program->subtasks[0].direction(Axis::thz)), Axis::thz),
               "vs+ff");
}

// ---- the language beyond the book's programs ----

TEST(TaskLanguage, SeveralBlocksCommentsAsciiAxesAndExplicitParameters) {
  const std::string text = R"(# Task 1 of §4.5.1 as one program (traded control)
TASK 1 - traded control: {
  SUBTASK 1.3: {          // align the camera with the contour
    task frame: fixed
    y: feature distance in camera frame 0 mm gain 2.5 /s
    theta_z: feature angle in camera frame 0 rad gain 4 1/s
    until thz feature angle >-0.1 rad and <0.1 rad
      and y feature distance <0.5 mm and >-0.5 mm
    timeout 20 s
  }
  SUBTASK 1.7: {
    with task frame: fixed
    y: force 20 N gain 3/s compliance 0.075 mm/N
    until y force > 15 N
    abort if time > 30 s or y force > 60 N
  }
}
SUBTASK home: {
  task frame: variable
  skill: go_home
  z: velocity 5 mm/s with feedforward
  thx: force 0 N·mm compliance 1e-6 rad/N·mm
  until elapsed time >= 1500 ms or relative distance ≥ 100 mm
}
)";
  auto parsed = parse_text(text);
  ASSERT_TRUE(parsed.ok) << parsed.error.pos.line << ":" << parsed.error.pos.column << ": "
                         << parsed.error.message;
  const Program& p = *parsed.program;
  ASSERT_EQ(p.subtask_count, 3);
  ASSERT_EQ(p.task_count, 2);
  EXPECT_TRUE(p.tasks[0].grouped);
  EXPECT_STREQ(p.tasks[0].title.c_str(), "1 - traded control");
  EXPECT_EQ(p.tasks[0].first, 0);
  EXPECT_EQ(p.tasks[0].count, 2);
  EXPECT_FALSE(p.tasks[1].grouped);
  EXPECT_EQ(p.subtasks[2].task_index, 1);

  const SubtaskSpec& s13 = p.subtasks[0];
  EXPECT_EQ(s13.direction(Axis::y).vision.gain, 2.5);
  EXPECT_EQ(s13.direction(Axis::thz).vision.gain, 4.0);
  EXPECT_EQ(s13.direction(Axis::x), velocity_direction(0));  // unspecified: velocity 0
  EXPECT_EQ(s13.timeout_s, 20.0);
  EXPECT_EQ(s13.until.count, 4);

  const SubtaskSpec& s17 = p.subtasks[1];
  EXPECT_EQ(s17.direction(Axis::y).force.gain, 3.0);
  EXPECT_EQ(s17.direction(Axis::y).force.compliance, 0.075);
  ASSERT_EQ(s17.abort_if.count, 2);
  EXPECT_EQ(s17.abort_if.items[1].connective, Connective::or_);
  EXPECT_EQ(s17.abort_if.items[0].subject, Subject::elapsed_time);
  EXPECT_EQ(s17.abort_if.items[0].value, 30.0);

  const SubtaskSpec& home = p.subtasks[2];
  EXPECT_STREQ(home.skill.c_str(), "go_home");
  EXPECT_TRUE(home.direction(Axis::z).feedforward);
  EXPECT_EQ(home.direction(Axis::thx).force.compliance, 1e-6);
  EXPECT_EQ(home.until.items[0].op, Comparator::greater_equal);
  EXPECT_EQ(home.until.items[0].value, 1.5);  // 1500 ms
  EXPECT_EQ(home.until.items[1].op, Comparator::greater_equal);

  // Round trip of everything above.
  auto again = parse_text(printed(p));
  ASSERT_TRUE(again.ok) << again.error.message << "\n" << printed(p);
  EXPECT_TRUE(*again.program == p) << printed(p);
  // Source positions point into the text (1-based lines, code-point columns).
  EXPECT_EQ(s13.until.items[0].pos.line, 7u);
  EXPECT_EQ(s13.until.items[0].pos.column, 11u);
  EXPECT_EQ(s13.until.items[1].pos.line, 7u);  // the implied subject: at its comparator
  EXPECT_EQ(s13.until.items[1].pos.column, 43u);
}

TEST(TaskLanguage, SharedForceVisionDirection) {
  auto parsed = parse_text(R"(TASK approach {
  task frame: fixed
  z: force -30 N gain 4/s compliance 0.075 mm/N and feature distance 0 mm gain 5/s
  θy: feature angle 0 rad and force 0 Nmm
  until z force < -25 N
})");
  ASSERT_TRUE(parsed.ok) << parsed.error.message;
  const SubtaskSpec& s = parsed.program->subtasks[0];
  DirectionSpec z = with_vision(force_direction(Axis::z, -30, 4, 0.075), Axis::z, 0, false, 5);
  EXPECT_EQ(s.direction(Axis::z), z);
  EXPECT_EQ(s.direction(Axis::thy), with_vision(force_direction(Axis::thy, 0), Axis::thy, 0));
  EXPECT_STREQ(form_label(form_of(s.direction(Axis::z)), Axis::z), "a1");
  EXPECT_STREQ(form_label(form_of(s.direction(Axis::thy)), Axis::thy), "p1");
  EXPECT_EQ(printed(Axis::z, s.direction(Axis::z)),
            "z force -30 N gain 4/s compliance 0.075 mm/N and feature distance 0 mm gain 5/s");
}

TEST(TaskLanguage, AdaptiveMarksAnAxialVelocityAsACruiseSpeed) {
  auto parsed = parse_text(R"(TASK fast contour {
  with task frame: variable - visual servoing
  x: velocity 100 mm/sec adaptive
  y: force 30 N
  θz: track on velocities with feedforward
  until relative distance > 550 mm
})");
  ASSERT_TRUE(parsed.ok) << parsed.error.message;
  const SubtaskSpec& s = parsed.program->subtasks[0];
  DirectionSpec x = velocity_direction(100);
  x.adaptive = true;
  EXPECT_EQ(s.direction(Axis::x), x);
  EXPECT_FALSE(s.direction(Axis::z).adaptive);
  EXPECT_EQ(printed(Axis::x, s.direction(Axis::x)), "x velocity 100 mm/s adaptive");
}

TEST(TaskLanguage, TrackingOnMomentAndOnForcesResolveTheirAxes) {
  auto parsed = parse_text(R"(TASK edge {
  task frame: fixed
  x: velocity 10 mm/s
  y: force 10 N
  z: track on moment with feedforward min force 3 N
}
TASK contour {
  task frame: variable
  x: force -20 N
  y: velocity 10 mm/s
  θz: track on forces gain 1.5/s
})");
  ASSERT_TRUE(parsed.ok) << parsed.error.message;
  const TrackingTerm& a3 = parsed.program->subtasks[0].direction(Axis::z).tracking;
  EXPECT_EQ(a3.source, TrackingSource::moment);
  EXPECT_EQ(a3.normal, Axis::y);   // (4.6): Δz = −M_x / F_y
  EXPECT_EQ(a3.tangent, Axis::x);
  EXPECT_EQ(a3.min_force, 3.0);
  const TrackingTerm& t = parsed.program->subtasks[1].direction(Axis::thz).tracking;
  EXPECT_EQ(t.normal, Axis::x);
  EXPECT_EQ(t.tangent, Axis::y);
  EXPECT_EQ(t.gain, 1.5);
}

TEST(TaskLanguage, SecondParseReusesTheProgramAndErrorStorage) {
  auto p = std::make_unique<Program>();
  ParseError e;
  const std::string bad = "SUBTASK a { task frame: fixed x: velocity 1 N }";
  EXPECT_FALSE(parse_program(bad.data(), bad.size(), *p, e));
  EXPECT_EQ(p->subtask_count, 0);
  const std::string good = "SUBTASK a { task frame: fixed x: velocity 1 mm/s }";
  EXPECT_TRUE(parse_program(good.data(), good.size(), *p, e));
  EXPECT_EQ(e.code, ParseErrorCode::ok);
  EXPECT_EQ(p->subtask_count, 1);
  EXPECT_EQ(p->subtasks[0].direction(Axis::x).velocity, 1.0);
}

TEST(TaskLanguage, ParserStateIsBounded) {
  // The documented bound covers the parser's own state; the Program is the caller's.
  EXPECT_LE(sizeof(ParseError), 200u);
  EXPECT_LT(sizeof(Program), 64u * 1024u);
}

}  // namespace
}  // namespace visforce::tff
