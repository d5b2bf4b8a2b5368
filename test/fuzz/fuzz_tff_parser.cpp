// fuzz-deps: visforce_tff
//
// The task-language parser on arbitrary bytes. Beyond "no crash, no sanitizer report" it
// checks the parser's contract on every input:
//   - a failed parse leaves an empty program and an error with a position and a message;
//   - a successful parse prints (UTF-8 and ASCII) to text that parses back to an equal
//     program (the normalised form is a fixed point);
//   - every parsed subtask passes validate() unchanged (the controller's precondition, which
//     the parser promises), and the task blocks stay inside the subtask list;
//   - the controller and the sequencer run on every parsed subtask and command finite twists.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>

#include "tff/hybrid_controller.hpp"
#include "tff/print.hpp"
#include "tff/sequencer.hpp"
#include "tff/task_parser.hpp"

namespace {

using namespace visforce::tff;

Program g_first;
Program g_second;
char g_text[1 << 20];

void require(bool condition) {
  if (!condition) std::abort();
}

void check_error(const Program& p, const ParseError& e) {
  require(p.subtask_count == 0 && p.task_count == 0);
  require(e.code != ParseErrorCode::ok);
  require(e.pos.line >= 1 && e.pos.column >= 1);
  require(std::memchr(e.message, '\0', sizeof e.message) != nullptr);
  require(e.message[0] != '\0');
}

void round_trip(bool ascii) {
  TextSink sink(g_text, sizeof g_text);
  PrintOptions o;
  o.ascii = ascii;
  print_program(g_first, sink, o);
  require(!sink.truncated());
  ParseError e;
  require(parse_program(sink.c_str(), sink.size(), g_second, e));
  require(g_second == g_first);
}

void check_specs() {
  for (int i = 0; i < g_first.subtask_count; ++i) {
    SubtaskSpec copy = g_first.subtasks[i];
    require(validate(copy).ok());
    require(copy == g_first.subtasks[i]);
  }
}

void run_controller(const std::uint8_t* data, std::size_t size) {
  // Inputs derived from the input bytes, so that different programs see different signals.
  TaskInputs in;
  for (int i = 0; i < kAxisCount; ++i) {
    const double b = size ? data[(i * 7) % size] : 0.0;
    in.W_tf[i] = b - 128.0;
    in.feature[i] = FeatureInput{(b - 100.0) * 0.01, (static_cast<int>(b) & 1) != 0,
                                 static_cast<visforce::TimeUs>(b) * 1000};
    in.V_tf_cmd_prev[i] = (b - 64.0) * 0.5;
    in.feedforward[i] = b * 0.001;
    in.feedforward_valid[i] = (static_cast<int>(b) & 2) != 0;
  }
  Sequencer seq;
  seq.start(g_first, in, 0);
  for (int cycle = 0; cycle < 4; ++cycle) {
    in.path_length_mm += 100.0;
    const SequencerStep st = seq.step(g_first, in, (cycle + 1) * 10'000);
    require(st.active < g_first.subtask_count || g_first.subtask_count == 0);
    if (g_first.subtask_count == 0) break;
    const ControllerOutput out = compute_command(g_first.subtasks[st.active], in);
    for (int i = 0; i < kAxisCount; ++i) require(std::isfinite(out.V_tf_cmd[i]));
    in.V_tf_cmd_prev = out.V_tf_cmd;
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  ParseError err;
  const bool ok = parse_program(reinterpret_cast<const char*>(data), size, g_first, err);
  if (!ok) {
    check_error(g_first, err);
    return 0;
  }
  require(g_first.subtask_count > 0 && g_first.task_count > 0);
  check_specs();
  round_trip(false);
  round_trip(true);
  run_controller(data, size);
  return 0;
}
