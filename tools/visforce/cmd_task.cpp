// visforce task check FILE.task: parse and validate a task program (docs/task-language.md).
// Exit 0 and the normalised program on stdout; exit 2 and `file:line:col: error: ...` on
// stderr when the program is malformed. Gains beyond the stability bound of the §3.3 loop
// models (for the given rates, filter and delays) are warned about on stderr.
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>

#include "subcommand.hpp"
#include "tff/loop_analysis.hpp"
#include "tff/print.hpp"
#include "tff/task_parser.hpp"

namespace {

namespace tff = visforce::tff;

struct CheckArgs {
  std::string file;
  bool ascii = false;
  double control_rate = 100.0;
  double force_fc = 2.5;
  int force_delay = 1;
  double vision_rate = 25.0;
  int vision_delay = 2;
};

std::string fmt(double v) {
  char b[64];
  std::snprintf(b, sizeof b, "%.4g", v);
  return b;
}

void warn_gain(const CheckArgs& a, const tff::SubtaskSpec& s, tff::Axis axis, const char* what,
               double gain, double bound, const std::string& loop) {
  if (!(gain >= bound)) return;
  tff::SourcePos pos = s.dir_pos[tff::index(axis)];
  if (pos.line == 0) pos = s.pos;
  std::cerr << a.file << ":" << pos.line << ":" << pos.column << ": warning: " << what
            << " gain " << fmt(gain) << "/s of " << tff::to_string(axis)
            << " is at or beyond the stability bound " << fmt(bound) << "/s of the " << loop
            << "\n";
}

void check_gains(const CheckArgs& a, const tff::Program& p) {
  const auto force_model =
      tff::force_loop_model({1.0, a.control_rate, a.force_fc, a.force_delay});
  const auto vision_model = tff::vision_loop_model({1.0, a.vision_rate, a.vision_delay});
  if (!force_model.ok() || !vision_model.ok()) {
    throw visforce::cli::UsageError("invalid loop parameters for the stability check");
  }
  const auto kf = tff::marginal_gain(force_model.value());
  const auto kv = tff::marginal_gain(vision_model.value());
  if (!kf.ok() || !kv.ok()) throw visforce::cli::Failure("stability bound: no convergence");
  const std::string force_loop = "force loop (" + fmt(a.control_rate) + " Hz, " +
                                 fmt(a.force_fc) + " Hz filter, " +
                                 std::to_string(a.force_delay) + " sample delay)";
  const std::string vision_loop = "vision loop (" + fmt(a.vision_rate) + " Hz, " +
                                  std::to_string(a.vision_delay) + " sample delay)";
  for (int i = 0; i < p.subtask_count; ++i) {
    const tff::SubtaskSpec& s = p.subtasks[i];
    for (tff::Axis axis : tff::kAllAxes) {
      const tff::DirectionSpec& d = s.direction(axis);
      if (d.type == tff::ControlType::force) {
        warn_gain(a, s, axis, "force", d.force.gain, kf.value(), force_loop);
      }
      if (d.type == tff::ControlType::vision || d.shared_vision) {
        warn_gain(a, s, axis, "vision", d.vision.gain, kv.value(), vision_loop);
      }
    }
  }
}

void run_check(const CheckArgs& a) {
  std::ifstream in(a.file, std::ios::binary);
  if (!in) throw visforce::cli::UsageError("cannot read '" + a.file + "'");
  std::ostringstream buffer;
  buffer << in.rdbuf();
  const std::string text = buffer.str();

  auto program = std::make_unique<tff::Program>();
  tff::ParseError err;
  if (!tff::parse_program(text.data(), text.size(), *program, err)) {
    std::cerr << a.file << ":" << err.pos.line << ":" << err.pos.column << ": error: "
              << err.message << "\n";
    throw visforce::cli::Failure("", 2);
  }
  check_gains(a, *program);

  std::string out(1 << 20, '\0');
  tff::TextSink sink(out.data(), out.size());
  tff::PrintOptions options;
  options.ascii = a.ascii;
  tff::print_program(*program, sink, options);
  if (sink.truncated()) throw visforce::cli::Failure("normalised program too large to print");
  std::cout << sink.c_str();
}

void setup_task(CLI::App& app) {
  auto* cmd = app.add_subcommand("task", "task programs in the task frame formalism");
  cmd->require_subcommand(1);
  static CheckArgs args;
  auto* check = cmd->add_subcommand(
      "check", "parse and validate a task program; print its normalised form");
  check->add_option("FILE", args.file, "task program (UTF-8 text)")->required();
  check->add_flag("--ascii", args.ascii, "print thx/thy/thz instead of θx/θy/θz");
  check->add_option("--control-rate", args.control_rate, "force loop rate for the stability check (Hz)")
      ->capture_default_str();
  check->add_option("--force-fc", args.force_fc, "force filter cut-off (Hz)")->capture_default_str();
  check->add_option("--force-delay", args.force_delay, "force loop delay (samples)")
      ->capture_default_str();
  check->add_option("--vision-rate", args.vision_rate, "vision rate (Hz)")->capture_default_str();
  check->add_option("--vision-delay", args.vision_delay, "vision delay (samples)")
      ->capture_default_str();
  check->callback([] { run_check(args); });
}

}  // namespace

VISFORCE_SUBCOMMAND(setup_task)
