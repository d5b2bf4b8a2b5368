#pragma once
// Normalised text form of a task program: every default made explicit, one line per
// direction ("x velocity 25 mm/s"), implied condition subjects written out. The output is
// itself a valid program: parsing it gives a Program equal (==) to the one printed.

#include "tff/task_spec.hpp"
#include "tff/text.hpp"

namespace visforce::tff {

struct PrintOptions {
  bool ascii = false;  ///< "thx" instead of "θx"
  int indent = 2;      ///< spaces per nesting level
};

/// "x velocity 25 mm/s", "y force 30 N gain 4/s compliance 0.09 mm/N", ... (no newline)
void print_direction(Axis a, const DirectionSpec& d, TextSink& out, const PrintOptions& o = {});
/// "θz feature angle > -0.1 rad and θz feature angle < 0.1 rad or time > 5 s"
void print_condition(const Condition& c, TextSink& out, const PrintOptions& o = {});
void print_comparison(const Comparison& c, TextSink& out, const PrintOptions& o = {});
/// One block "SUBTASK 1.3 {" ... "}" with a trailing newline, indented by `level`.
void print_subtask(const SubtaskSpec& s, TextSink& out, const PrintOptions& o = {}, int level = 0);
void print_program(const Program& p, TextSink& out, const PrintOptions& o = {});

}  // namespace visforce::tff
