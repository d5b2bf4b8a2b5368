// visforce version: the version of the tools and of the firmware sources they were built from.
#include <iostream>

#include "subcommand.hpp"

namespace {

void setup_version(CLI::App& app) {
  auto* cmd = app.add_subcommand("version", "print the visforce version");
  cmd->callback([] { std::cout << "visforce " << VISFORCE_VERSION_STRING << "\n"; });
}

}  // namespace

VISFORCE_SUBCOMMAND(setup_version)
