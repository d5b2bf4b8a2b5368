#pragma once
// Host-side helper of the recorded timing tests (docs/timing.md, "Recorded inputs"): a recording
// of an emulator run (visforce-emu run ... --record-io DIR) held in memory, and a replay of it
// through the real partitions (hal/replay/replay_rig.hpp) whose steps a driver can time one by
// one: callgrind_replay (instruction budgets) and bench_replay (Google Benchmark).
#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "replay/replay_rig.hpp"

namespace visforce::timing {

namespace rp = hal::replay;

inline std::vector<std::uint8_t> read_file(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw std::runtime_error("cannot read " + path + " (record one with visforce-emu run ... --record-io DIR)");
  return std::vector<std::uint8_t>(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
}

/// The five files of a recording, in memory.
struct Recording {
  explicit Recording(const std::string& dir)
      : setup(read_file(dir + "/setup.bin")), control(read_file(dir + "/control.bin")), vision(read_file(dir + "/vision.bin")) {}
  std::vector<std::uint8_t> setup, control, vision;
};

class NullSink final : public rp::ReplaySink {
 public:
  bool write(const void*, std::size_t) override { return true; }
};

/// One pass over a recording: both partitions constructed, then stepped in the emulator's order
/// by step(), which runs the next step of either partition and says which it was.
class RecordedReplay {
 public:
  enum class Next { control, vision, end };

  explicit RecordedReplay(const Recording& r)
      : setup_src_(r.setup.data(), r.setup.size()),
        control_src_(r.control.data(), r.control.size()),
        vision_src_(r.vision.data(), r.vision.size()),
        setup_(std::make_unique<rp::ReplaySetup>()) {
    if (rp::load_setup(setup_src_, *setup_) != rp::ReplayError::ok) throw std::runtime_error("not a recording (setup.bin)");
    control_buf_.resize(setup_->header.max_control_group + 64);
    vision_buf_.resize(setup_->header.max_vision_group + 64);
    control_in_ = std::make_unique<rp::GroupStream>(control_src_, control_buf_.data(), control_buf_.size());
    vision_in_ = std::make_unique<rp::GroupStream>(vision_src_, vision_buf_.data(), vision_buf_.size());
    rig_ = std::make_unique<rp::ReplayRig>(*setup_, *control_in_, *vision_in_, control_out_, sizeof control_out_,
                                           vision_out_, sizeof vision_out_);
    if (rig_->start(sink_, sink_) != rp::ReplayError::ok) throw std::runtime_error("the recording's construction groups failed");
  }

  rp::ReplayRig& rig() { return *rig_; }

  /// Which partition steps next (the emulator's lockstep order) and at what recorded time.
  Next peek(std::int64_t& t_us) {
    const rp::GroupHeader* v = vision_in_->peek();
    if (v != nullptr && v->control_before <= rig_->control_done()) {
      t_us = v->t_us;
      return Next::vision;
    }
    const rp::GroupHeader* c = control_in_->peek();
    if (c == nullptr) return Next::end;
    t_us = c->t_us;
    return Next::control;
  }

  /// Runs the step peek() announced.
  void run(Next n) {
    const rp::ReplayError e = n == Next::vision ? rig_->vision_step(sink_) : rig_->control_step(sink_);
    if (e != rp::ReplayError::ok) throw std::runtime_error(std::string("replay failed: ") + rp::to_string(e));
    if (rig_->mismatched_steps() != 0) throw std::runtime_error("the replay no longer matches the recording");
  }

 private:
  rp::MemorySource setup_src_, control_src_, vision_src_;
  std::unique_ptr<rp::ReplaySetup> setup_;
  std::vector<std::uint8_t> control_buf_, vision_buf_;
  std::unique_ptr<rp::GroupStream> control_in_, vision_in_;
  std::uint8_t control_out_[64 * 1024] = {};
  std::uint8_t vision_out_[64 * 1024] = {};
  NullSink sink_;
  std::unique_ptr<rp::ReplayRig> rig_;
};

}  // namespace visforce::timing
