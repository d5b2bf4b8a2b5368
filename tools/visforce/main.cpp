// visforce: host command line for the visforce controller (kinematics, filters, task programs,
// loop analysis, vision algorithms on images, calibration, CAN tools). See docs/user-guide.md.
#include <cstdio>
#include <iostream>
#include <vector>

#include "subcommand.hpp"

#ifndef VISFORCE_VERSION_STRING
#define VISFORCE_VERSION_STRING "unknown"
#endif

namespace visforce::cli {

static std::vector<Setup>& registry() {
  static std::vector<Setup> r;
  return r;
}

bool register_subcommand(Setup setup) {
  registry().push_back(setup);
  return true;
}

}  // namespace visforce::cli

int main(int argc, char** argv) {
  CLI::App app{"visforce: vision/force servoing in the task frame formalism (host tools)",
               "visforce"};
  app.set_version_flag("--version", VISFORCE_VERSION_STRING);
  app.require_subcommand(1);
  app.fallthrough(false);
  for (auto setup : visforce::cli::registry()) setup(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "visforce: error: " << e.what() << "\n";
    std::cerr << "run 'visforce --help' for usage\n";
    return 2;
  } catch (const visforce::cli::UsageError& e) {
    std::cerr << "visforce: error: " << e.what() << "\n";
    return 2;
  } catch (const visforce::cli::Failure& e) {
    if (*e.what()) std::cerr << "visforce: " << e.what() << "\n";
    return e.exit_code;
  } catch (const std::exception& e) {
    std::cerr << "visforce: internal error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
