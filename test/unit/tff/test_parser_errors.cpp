// Malformed programs: each gives the expected error code at the expected line and column,
// with a message that says what was expected; the Program is left empty (no partial spec).
#include <gtest/gtest.h>

#include <string>

#include "no_allocation.hpp"
#include "tff_test_util.hpp"

namespace visforce::tff {
namespace {

struct Bad {
  const char* name;
  std::string text;
  ParseErrorCode code;
  std::uint32_t line;
  std::uint32_t column;
  const char* message;  // a substring of the message
};

// A valid subtask header to build on.
const std::string H = "SUBTASK s: {\ntask frame: fixed\n";

std::vector<Bad> bad_programs() {
  using E = ParseErrorCode;
  return {
      {"empty_file", "", E::expected_block, 1, 1, "empty program"},
      {"only_comments", "# nothing\n// here\n", E::expected_block, 3, 1, "empty program"},
      {"not_a_block", "velocity 10 mm/sec", E::expected_block, 1, 1,
       "expected TASK or SUBTASK, found 'velocity'"},
      {"lower_case_block", "subtask 1.3: {", E::wrong_keyword_case, 1, 1,
       "must be written 'SUBTASK'"},
      {"missing_title", "SUBTASK : {\n}", E::bad_title, 1, 9, "expected a title"},
      {"title_too_long", "TASK " + std::string(81, 'a') + " {\n}", E::bad_title, 1, 6,
       "longer than 80 bytes"},
      {"missing_brace", "SUBTASK 1.3:\ntask frame: fixed\n}", E::expected_token, 2, 1,
       "expected '{' after the title, found 'task'"},
      {"unclosed_block", H + "x: velocity 0 mm/sec\n", E::unexpected_end, 4, 1,
       "expected '}' to close the block opened at line 1"},
      {"missing_relation", "SUBTASK s: {\nx: velocity 0 mm/sec\n}", E::missing_relation, 3, 1,
       "missing 'task frame:' line"},
      {"bad_relation", "SUBTASK s: {\ntask frame: rotating\n}", E::expected_token, 2, 13,
       "expected 'fixed', 'variable' or 'variable - visual servoing'"},
      {"bad_visual_servoing", "SUBTASK s: {\nwith task frame: variable - visual\n}",
       E::expected_token, 3, 1, "expected 'servoing' after 'variable - visual'"},
      {"relation_twice", H + "with task frame: variable\n}", E::duplicate, 3, 1,
       "given twice"},
      {"missing_colon_after_frame", "SUBTASK s: {\ntask frame fixed\n}", E::expected_token, 2,
       12, "expected ':' after 'task frame'"},
      {"unknown_line", H + "speed: 10 mm/sec\n}", E::unknown_keyword, 3, 1,
       "expected a direction (x, y, z, θx, θy, θz)"},
      {"latex_artefact", H + "$x$: velocity 0 mm/sec\n}", E::unknown_keyword, 3, 1,
       "found character '$'"},
      {"duplicate_direction", H + "y: force 20 N\ny: velocity 0 mm/sec\n}", E::duplicate, 4, 1,
       "direction y given twice (first at line 3)"},
      {"unknown_control_type", H + "x: position 10 mm\n}", E::expected_token, 3, 4,
       "expected 'velocity', 'force', 'feature' or 'track' after 'x:'"},
      {"capitalised_control_type", H + "x: Velocity 10 mm/sec\n}", E::wrong_keyword_case, 3, 4,
       "must be written 'velocity'"},
      {"missing_number", H + "x: velocity mm/sec\n}", E::expected_number, 3, 13,
       "expected a number after 'velocity', found 'mm'"},
      {"missing_unit", H + "x: velocity 25\n}", E::expected_unit, 3, 15,
       "expected a unit for an axial velocity (mm/s)"},
      {"velocity_unit_on_polar", H + "θz: velocity 0 mm/sec\n}", E::wrong_unit, 3, 16,
       "wrong unit 'mm/sec' for a polar velocity: expected rad/s or rad/sec"},
      {"force_unit_on_polar", H + "θx: force 0 N\n}", E::wrong_unit, 3, 13,
       "expected Nmm or N·mm"},
      {"moment_unit_on_axial", H + "z: force -15 Nmm\n}", E::wrong_unit, 3, 14,
       "wrong unit 'Nmm' for an axial force: expected N"},
      {"newton_metre", H + "θy: force 1 Nm\n}", E::wrong_unit, 3, 13, "expected Nmm"},
      {"too_many_digits", H + "x: velocity 1.0000000000000001 mm/sec\n}", E::bad_number, 3, 13,
       "more than 15 significant digits"},
      {"number_out_of_range", H + "x: velocity 1e20 mm/sec\n}", E::bad_number, 3, 13,
       "out of range"},
      {"distance_on_polar", H + "θz: feature distance 0 mm\n}", E::axis_mismatch, 3, 13,
       "'feature distance' needs an axial direction"},
      {"angle_on_axial", H + "y: feature angle 0 rad\n}", E::axis_mismatch, 3, 12,
       "'feature angle' needs a polar direction"},
      {"feature_unit", H + "y: feature distance 0 rad\n}", E::wrong_unit, 3, 23,
       "expected mm"},
      {"camera_frame_typo", H + "y: feature distance in camera 0 mm\n}", E::expected_token, 3,
       31, "expected 'frame' after 'in camera'"},
      {"track_on_axial", H + "y: force 10 N\nx: track on velocities\n}", E::axis_mismatch, 4,
       13, "needs a polar direction"},
      {"track_on_moment_polar", H + "y: force 10 N\nθz: track on moment\n}",
       E::axis_mismatch, 4, 14, "needs an axial direction"},
      {"track_without_force", H + "x: velocity 25 mm/sec\nθz: track on velocities\n}",
       E::tracking_needs_force, 4, 1,
       "tracking in θz needs exactly one force direction among x and y (found none)"},
      {"track_ambiguous", H + "x: force 5 N\ny: force 30 N\nθz: track on forces\n}",
       E::tracking_needs_force, 5, 1, "(found both)"},
      {"track_source", H + "θz: track on vision\n}", E::expected_token, 3, 14,
       "expected 'velocities', 'forces' or 'moment'"},
      {"gain_on_velocity", H + "x: velocity 10 mm/sec gain 4/s\n}", E::invalid_combination, 3,
       23, "a velocity term takes no gain"},
      {"gain_unit", H + "y: force 10 N gain 4 Hz\n}", E::wrong_unit, 3, 22,
       "expected /s or 1/s"},
      {"gain_zero", H + "y: force 10 N gain 0/s\n}", E::value_not_positive, 3, 20,
       "the gain must be greater than 0"},
      {"gain_negative", H + "y: feature distance 0 mm gain -3/s\n}", E::value_not_positive, 3,
       31, "must be greater than 0"},
      {"gain_twice", H + "y: force 10 N gain 4/s gain 3/s\n}", E::duplicate, 3, 24,
       "gain given twice"},
      {"adaptive_on_force", H + "y: force 10 N adaptive\n}", E::invalid_combination, 3, 15,
       "'adaptive' belongs to an axial velocity term"},
      {"adaptive_polar", H + "θz: velocity 0.1 rad/sec adaptive\n}", E::invalid_combination, 3, 26,
       "'adaptive' belongs to an axial velocity term"},
      {"adaptive_twice", H + "x: velocity 80 mm/sec adaptive adaptive\n}", E::duplicate, 3, 32,
       "'adaptive' given twice"},
      {"compliance_on_vision", H + "y: feature distance 0 mm compliance 0.1 mm/N\n}",
       E::invalid_combination, 3, 26, "'compliance' belongs to a force term"},
      {"compliance_unit", H + "y: force 10 N compliance 0.09 N/mm\n}", E::wrong_unit, 3, 31,
       "expected mm/N"},
      {"min_speed_on_forces", H + "y: force 10 N\nθz: track on forces min speed 2 mm/s\n}",
       E::invalid_combination, 4, 21, "'min speed' belongs to 'track on velocities'"},
      {"velocity_and_force", H + "y: velocity 0 mm/sec and force 10 N\n}",
       E::invalid_combination, 3, 26, "only a force and a feature term can share a direction"},
      {"three_terms", H + "y: force 10 N and feature distance 0 mm and force 5 N\n}",
       E::invalid_combination, 3, 41, "at most two terms share a direction"},
      {"feedforward_twice", H + "x: velocity 1 mm/s with feedforward with feedforward\n}",
       E::duplicate, 3, 37, "'with feedforward' given twice"},
      {"until_without_condition", H + "until }", E::expected_token, 3, 7,
       "expected a condition"},
      {"until_missing_comparator", H + "until y force 15 N }", E::expected_token, 3, 15,
       "expected a comparison ('<', '>', '<=', '>=') in the 'until' clause, found '15'"},
      {"until_wrong_unit", H + "until y force > 15 mm }", E::wrong_unit, 3, 20,
       "wrong unit 'mm' for a force condition: expected N"},
      {"until_implied_first", H + "until > 15 N }", E::expected_token, 3, 7,
       "expected a condition"},
      {"until_feature_on_wrong_axis", H + "until θz feature distance < 1 mm }",
       E::axis_mismatch, 3, 18, "'feature distance' needs an axial direction"},
      {"until_dangling_and", H + "until y force > 15 N and }", E::expected_token, 3, 26,
       "expected a condition"},
      {"until_capital_and", H + "until y force > 15 N AND < 20 N }", E::wrong_keyword_case, 3,
       22, "must be written 'and'"},
      {"until_twice", H + "until time > 1 s\nuntil time > 2 s\n}", E::duplicate, 4, 1,
       "one 'until' clause"},
      {"relative_without_distance", H + "until relative > 250 mm }", E::expected_token, 3, 16,
       "expected 'distance' after 'relative'"},
      {"time_unit", H + "until time > 5 min }", E::wrong_unit, 3, 16,
       "expected s, sec or ms"},
      {"abort_without_if", H + "abort y force > 50 N\n}", E::expected_token, 3, 7,
       "expected 'if' after 'abort'"},
      {"timeout_zero", H + "timeout 0 s\n}", E::value_not_positive, 3, 9,
       "the timeout must be greater than 0"},
      {"timeout_twice", H + "timeout 5 s\ntimeout 6 s\n}", E::duplicate, 4, 1,
       "'timeout' given twice"},
      {"too_many_comparisons",
       H + "until time > 1 s" + [] {
         std::string s;
         for (int i = 0; i < kMaxComparisons; ++i) s += " or time > 1 s";
         return s;
       }() + "\n}",
       E::too_many_comparisons, 3, 175, "more than 12 comparisons"},
      {"nested_subtask", H + "SUBTASK inner: {\n}\n}", E::bad_nesting, 3, 1,
       "blocks cannot be nested here"},
      {"task_in_task", "TASK outer: {\nSUBTASK a: {\ntask frame: fixed\n}\nTASK b: {\n}\n}",
       E::bad_nesting, 5, 1, "a TASK cannot contain another TASK"},
      {"group_with_direction",
       "TASK outer: {\nSUBTASK a: {\ntask frame: fixed\n}\nx: velocity 0 mm/sec\n}",
       E::bad_nesting, 5, 1, "expected SUBTASK or '}'"},
      {"control_character_in_title", std::string("TASK a\x01 b {\n}"), E::bad_title, 1, 7,
       "control character"},
      {"malformed_utf8_in_title", std::string("TASK a\xC3 {\n}"), E::bad_title, 1, 7,
       "malformed UTF-8"},
      {"stray_byte", H + "x: velocity 0 mm/sec \xFF\n}", E::unknown_keyword, 3, 22,
       "byte 0xFF"},
      {"text_after_block", H + "}\nuntil time > 1 s", E::expected_block, 4, 1,
       "expected TASK or SUBTASK, found 'until'"},
      {"skill_not_identifier", H + "skill: 42\n}", E::expected_token, 3, 8,
       "expected a skill name"},
      {"too_many_subtasks",
       [] {
         std::string s;
         for (int i = 0; i <= kMaxSubtasks; ++i) s += "SUBTASK " + std::to_string(i) + " { task frame: fixed }\n";
         return "TASK all {\n" + s + "}";
       }(),
       E::too_many_subtasks, 34, 1, "more than 32 subtasks"},
      {"too_many_tasks",
       [] {
         std::string s;
         for (int i = 0; i <= kMaxTasks; ++i) s += "TASK " + std::to_string(i) + " { task frame: fixed }\n";
         return s;
       }(),
       E::too_many_tasks, 17, 1, "more than 16 top-level blocks"},
  };
}

class MalformedProgram : public ::testing::TestWithParam<Bad> {};

TEST_P(MalformedProgram, GivesTheRightErrorAndNoSpec) {
  const Bad& b = GetParam();
  auto program = std::make_unique<Program>();
  // Pre-fill the output to prove that a failed parse leaves nothing behind.
  const std::string good = "SUBTASK old { task frame: fixed x: velocity 3 mm/s }";
  ParseError err;
  ASSERT_TRUE(parse_program(good.data(), good.size(), *program, err));
  bool ok = true;
  EXPECT_NO_ALLOCATION(ok = parse_program(b.text.data(), b.text.size(), *program, err));
  EXPECT_FALSE(ok);
  EXPECT_EQ(err.code, b.code) << to_string(err.code) << ": " << err.message;
  EXPECT_EQ(err.pos.line, b.line) << err.message;
  EXPECT_EQ(err.pos.column, b.column) << err.message;
  EXPECT_NE(std::string(err.message).find(b.message), std::string::npos)
      << "message: " << err.message << "\nexpected to contain: " << b.message;
  EXPECT_EQ(program->subtask_count, 0);
  EXPECT_EQ(program->task_count, 0);
  EXPECT_TRUE(*program == Program{});
  EXPECT_TRUE(program->subtasks[0] == SubtaskSpec{});
}

INSTANTIATE_TEST_SUITE_P(Errors, MalformedProgram, ::testing::ValuesIn(bad_programs()),
                         [](const ::testing::TestParamInfo<Bad>& param_info) {
                           return std::string(param_info.param.name);
                         });

TEST(MalformedProgram, ThereAreAtLeastThirtyCases) { EXPECT_GE(bad_programs().size(), 30u); }

TEST(MalformedProgram, EveryPrefixOfABookProgramFailsCleanlyOrParses) {
  // Truncations are the most common malformation (an editor crash, a short read): none may
  // crash, and only complete programs parse.
  const std::string text = test::read_text(test::program_path("subtask_1_3.task"));
  auto program = std::make_unique<Program>();
  ParseError err;
  int parsed = 0;
  for (size_t n = 0; n < text.size(); ++n) {
    if (parse_program(text.data(), n, *program, err)) {
      ++parsed;
    } else {
      EXPECT_EQ(program->subtask_count, 0);
      EXPECT_NE(err.code, ParseErrorCode::ok);
      EXPECT_GE(err.pos.line, 1u);
    }
  }
  EXPECT_EQ(parsed, 1);  // only the prefix that ends with the closing brace (no newline)
  EXPECT_TRUE(parse_program(text.data(), text.size(), *program, err));
}

TEST(MalformedProgram, NullTextIsAnEmptyProgram) {
  auto program = std::make_unique<Program>();
  ParseError err;
  EXPECT_FALSE(parse_program(nullptr, 10, *program, err));
  EXPECT_EQ(err.code, ParseErrorCode::expected_block);
}

}  // namespace
}  // namespace visforce::tff
