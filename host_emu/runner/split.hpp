#pragma once
// Splitting a line at a separator, every field kept (empty ones too): sweep grids and seed
// ranges, campaign globs, the CSV logs the invariants read (which quote nothing).

#include <string>
#include <vector>

namespace visforce::emu {

inline std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : s) {
    if (c == sep) {
      out.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  out.push_back(cur);
  return out;
}

}  // namespace visforce::emu
