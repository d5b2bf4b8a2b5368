#pragma once
// Output files a reader sees whole or not at all: written under NAME.part and renamed (the
// run's logs and summary, sweep and campaign results).

#include <string>

namespace visforce::emu {

/// Throws std::runtime_error when the file cannot be written.
void write_whole_file(const std::string& path, const std::string& text);

}  // namespace visforce::emu
