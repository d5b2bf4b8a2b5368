// Replays fuzz inputs through a target's LLVMFuzzerTestOneInput without libFuzzer, so that
// every host preset (and compiler) exercises the fuzz targets on their corpora:
//   fuzz_replay_<name> [FILE|DIR]...
// Directories are read recursively in sorted order; an empty input is always fed first.
// A crash or sanitizer report fails the run; otherwise it prints the count and exits 0.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <memory>
#include <string>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);
extern "C" __attribute__((weak)) int LLVMFuzzerInitialize(int* argc, char*** argv);

namespace {

void feed(const std::vector<char>& bytes) {
  // An exactly sized heap copy, so that AddressSanitizer sees any read past the end.
  std::unique_ptr<std::uint8_t[]> copy(new std::uint8_t[bytes.size() ? bytes.size() : 1]);
  std::copy(bytes.begin(), bytes.end(), copy.get());
  LLVMFuzzerTestOneInput(copy.get(), bytes.size());
}

}  // namespace

int main(int argc, char** argv) {
  if (LLVMFuzzerInitialize) LLVMFuzzerInitialize(&argc, &argv);
  std::vector<std::filesystem::path> files;
  for (int i = 1; i < argc; ++i) {
    const std::filesystem::path p = argv[i];
    if (std::filesystem::is_directory(p)) {
      for (const auto& e : std::filesystem::recursive_directory_iterator(p)) {
        if (e.is_regular_file()) files.push_back(e.path());
      }
    } else if (std::filesystem::is_regular_file(p)) {
      files.push_back(p);
    } else {
      std::cerr << "fuzz replay: no such file or directory: " << p << "\n";
      return 2;
    }
  }
  std::sort(files.begin(), files.end());
  feed({});
  for (const auto& f : files) {
    std::ifstream in(f, std::ios::binary);
    feed(std::vector<char>(std::istreambuf_iterator<char>(in), {}));
  }
  std::cout << "fuzz replay: " << files.size() + 1 << " inputs (" << files.size()
            << " files and the empty input), no failure\n";
  return 0;
}
