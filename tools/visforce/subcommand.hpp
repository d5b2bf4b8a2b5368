#pragma once
// The `visforce` CLI is one executable with subcommands; each lives in its own cmd_<name>.cpp
// and registers itself with VISFORCE_SUBCOMMAND(setup_function). A setup function adds its
// CLI11 subcommand and a callback. Exit status: 0 success, 1 the operation failed, 2 bad
// arguments or input (with a message on stderr).

#include <CLI/CLI.hpp>
#include <stdexcept>
#include <string>

namespace visforce::cli {

using Setup = void (*)(CLI::App& app);

/// Adds a subcommand setup function to the registry; returns true (for static registration).
bool register_subcommand(Setup setup);

/// Bad arguments or malformed input: the CLI prints "error: <what>" and exits 2.
struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// The operation ran but failed (e.g. a check found errors): exit 1 after the callback's output.
struct Failure : std::runtime_error {
  explicit Failure(const std::string& what, int code = 1) : std::runtime_error(what), exit_code(code) {}
  int exit_code;
};

}  // namespace visforce::cli

#define VISFORCE_SUBCOMMAND_CAT2_(a, b) a##b
#define VISFORCE_SUBCOMMAND_CAT_(a, b) VISFORCE_SUBCOMMAND_CAT2_(a, b)
#define VISFORCE_SUBCOMMAND(setup)                                                          \
  namespace {                                                                               \
  [[maybe_unused]] const bool VISFORCE_SUBCOMMAND_CAT_(vf_subcommand_registered_, __LINE__) = \
      ::visforce::cli::register_subcommand(setup);                                          \
  }
