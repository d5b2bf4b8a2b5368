#include "runner/whole_file.hpp"

#include <filesystem>
#include <fstream>
#include <stdexcept>

namespace visforce::emu {

void write_whole_file(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".part";
  {
    std::ofstream o(tmp);
    o << text;
    o.flush();
    if (!o) throw std::runtime_error("cannot write " + path);
  }
  std::filesystem::rename(tmp, path);
}

}  // namespace visforce::emu
