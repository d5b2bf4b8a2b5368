#pragma once
// Comma-separated number lists on the command line ("X,Y,Z", "U0,V0,W,H"): one parser for all
// subcommands, throwing UsageError (exit 2) with the option's name.
#include <cstddef>
#include <sstream>
#include <string>
#include <vector>

#include "subcommand.hpp"

namespace visforce::cli {

/// Parses exactly `count` comma-separated numbers; `what` names the option in messages.
inline std::vector<double> parse_number_list(const std::string& text, std::size_t count, const std::string& what) {
  std::vector<double> v;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    std::size_t used = 0;
    double x = 0;
    try {
      x = std::stod(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != item.size()) throw UsageError(what + ": '" + item + "' is not a number");
    v.push_back(x);
  }
  if (v.size() != count) throw UsageError(what + " needs " + std::to_string(count) + " comma-separated values");
  return v;
}

}  // namespace visforce::cli
