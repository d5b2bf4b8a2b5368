// visforce-replay: replays a recording of an emulator run (visforce-emu run ... --record-io DIR)
// through the host build of both partitions, in the emulator's lockstep order, and writes their
// outputs (hal/replay/out_fields.hpp) for the comparer (tools/scripts/pil_compare.py):
//
//   visforce-replay RECORDING_DIR --out OUT_DIR [--max-control N]
//
// Exit status 0 when every step matched its recorded calls, 1 when the replay diverged or
// failed, 2 for bad arguments. docs/timing.md, "Processor in the loop".
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "replay/replay_rig.hpp"

namespace {

namespace rp = visforce::hal::replay;

class FileSource final : public rp::ReplaySource {
 public:
  explicit FileSource(const std::string& path) : f_(std::fopen(path.c_str(), "rb")) {}
  ~FileSource() {
    if (f_) std::fclose(f_);
  }
  bool ok() const { return f_ != nullptr; }
  std::size_t read(void* dst, std::size_t n) override { return std::fread(dst, 1, n, f_); }

 private:
  std::FILE* f_;
};

class FileSink final : public rp::ReplaySink {
 public:
  explicit FileSink(const std::string& path) : f_(std::fopen(path.c_str(), "wb")) {}
  ~FileSink() {
    if (f_) std::fclose(f_);
  }
  bool ok() const { return f_ != nullptr; }
  bool write(const void* src, std::size_t n) override { return std::fwrite(src, 1, n, f_) == n; }

 private:
  std::FILE* f_;
};

int usage(const char* msg) {
  std::fprintf(stderr, "visforce-replay: %s\nusage: visforce-replay RECORDING_DIR --out OUT_DIR [--max-control N]\n", msg);
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  std::string in_dir, out_dir;
  unsigned long max_control = 0;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--out" && i + 1 < argc) {
      out_dir = argv[++i];
    } else if (a == "--max-control" && i + 1 < argc) {
      max_control = std::strtoul(argv[++i], nullptr, 10);
    } else if (!a.empty() && a[0] != '-' && in_dir.empty()) {
      in_dir = a;
    } else {
      return usage(("unexpected argument '" + a + "'").c_str());
    }
  }
  if (in_dir.empty() || out_dir.empty()) return usage("a recording folder and --out are required");
  std::filesystem::create_directories(out_dir);

  FileSource setup_src(in_dir + "/setup.bin");
  FileSource control_src(in_dir + "/control.bin");
  FileSource vision_src(in_dir + "/vision.bin");
  if (!setup_src.ok() || !control_src.ok() || !vision_src.ok()) return usage(("no recording in " + in_dir).c_str());
  static rp::ReplaySetup setup;  // large: static storage, as on the board
  const rp::ReplayError se = rp::load_setup(setup_src, setup);
  if (se != rp::ReplayError::ok) {
    std::fprintf(stderr, "visforce-replay: %s/setup.bin: %s\n", in_dir.c_str(), rp::to_string(se));
    return 1;
  }
  std::vector<std::uint8_t> control_buf(setup.header.max_control_group + 64);
  std::vector<std::uint8_t> vision_buf(setup.header.max_vision_group + 64);
  std::vector<std::uint8_t> control_out(64 * 1024), vision_out(64 * 1024);
  rp::GroupStream control_in(control_src, control_buf.data(), control_buf.size());
  rp::GroupStream vision_in(vision_src, vision_buf.data(), vision_buf.size());
  FileSink control_sink(out_dir + "/control_out.bin");
  FileSink vision_sink(out_dir + "/vision_out.bin");
  if (!control_sink.ok() || !vision_sink.ok()) return usage(("cannot write to " + out_dir).c_str());

  static std::optional<rp::ReplayRig> rig;
  rig.emplace(setup, control_in, vision_in, control_out.data(), control_out.size(), vision_out.data(), vision_out.size());
  rp::ReplayError e = rig->start(control_sink, vision_sink);
  if (e == rp::ReplayError::ok) e = rig->run_lockstep(control_sink, vision_sink, static_cast<std::uint32_t>(max_control));
  std::printf("visforce-replay: %s: control steps %u, vision steps %u, mismatched steps %u, late vision steps %u%s%s\n",
              setup.header.scenario, rig->control_done(), rig->vision_done(), rig->mismatched_steps(),
              rig->late_vision_steps(), e == rp::ReplayError::ok ? "" : ", error: ", e == rp::ReplayError::ok ? "" : rp::to_string(e));
  return e == rp::ReplayError::ok && rig->mismatched_steps() == 0 ? 0 : 1;
}
