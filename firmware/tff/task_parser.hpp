#pragma once
// The task language (docs/task-language.md): parses the programs of §4.5 and §6.3 — and the
// normalised form print.hpp writes — into a Program.
//
// Memory: the parser writes only into the caller's Program and ParseError; its own state is a
// fixed struct on the stack (kParserStateBytes at most, no recursion beyond the two block
// levels, no allocation). Input is limited to kMaxSourceBytes. On error the Program is reset
// to empty: there is never a partial spec.

#include <cstddef>
#include <cstdint>

#include "tff/task_spec.hpp"

namespace visforce::tff {

inline constexpr std::size_t kMaxSourceBytes = 1u << 20;  ///< 1 MiB
inline constexpr std::size_t kMaxErrorMessage = 160;      ///< bytes, including the NUL
inline constexpr std::size_t kParserStateBytes = 512;     ///< upper bound of the parser's state

enum class ParseErrorCode : std::uint8_t {
  ok = 0,
  input_too_large,
  unexpected_character,   ///< a byte that starts no token (or malformed UTF-8)
  expected_block,         ///< TASK or SUBTASK expected
  wrong_keyword_case,     ///< a keyword in the wrong case ("Until", "task")
  bad_title,              ///< empty, too long, or with control characters
  expected_token,         ///< a specific keyword or symbol was expected
  unknown_keyword,        ///< something else where a line or clause should start
  expected_number,
  bad_number,             ///< too many significant digits or out of range
  expected_unit,
  wrong_unit,             ///< a unit that does not fit the direction or subject
  value_not_positive,     ///< gain, compliance, minimum or timeout <= 0
  duplicate,              ///< a direction, clause, modifier or header line given twice
  missing_relation,       ///< no "task frame:" line in a subtask
  invalid_combination,    ///< shared terms or modifiers that do not go together
  axis_mismatch,          ///< feature/tracking kind that does not fit the axis
  tracking_needs_force,   ///< tracking without (exactly one) normal force direction
  too_many_subtasks,
  too_many_tasks,
  too_many_comparisons,
  bad_nesting,            ///< TASK in a group, SUBTASK in a subtask, empty group, mixed group
  unexpected_end,         ///< end of file inside a block
};
const char* to_string(ParseErrorCode c);

struct ParseError {
  ParseErrorCode code = ParseErrorCode::ok;
  SourcePos pos;
  char message[kMaxErrorMessage] = {};
};

/// Parses `size` bytes of UTF-8 `text` into `out`. Returns true on success; otherwise `out` is
/// empty and `err` holds the first error (line, column, code, message saying what was
/// expected). Never reads beyond text + size; the text need not be NUL-terminated.
bool parse_program(const char* text, std::size_t size, Program& out, ParseError& err);

/// Resets a program to empty (no subtasks, no tasks, every entry default).
void reset(Program& p);

}  // namespace visforce::tff
