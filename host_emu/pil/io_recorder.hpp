#pragma once
// Recording of the partitions' I/O during an emulator run (docs/timing.md, "Processor in the
// loop"): a decorator around the emulator's HAL bundle that passes every call through and
// writes it, with its answer, in the format of hal/replay/io_format.hpp. One decorated bundle
// per partition, so the control and vision calls land in their own streams; the runner marks
// the steps (begin_*/end_*), and after each step the outputs the replay must reproduce (HAL
// outputs and the partition's published state, hal/replay/out_fields.hpp) are written too.
//
//   visforce-emu run host_emu/scenarios/sine_feedforward.toml --out RUN --record-io RUN/io
//
// Lockstep only (the real-time scheduler's interleaving is not reproducible).

#include <cstdint>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "partitions/control_partition.hpp"
#include "partitions/firmware_config.hpp"
#include "partitions/vision_partition.hpp"
#include "replay/io_format.hpp"
#include "replay/out_fields.hpp"
#include "visforce/hal/hal.hpp"

namespace visforce::emu::pil {

struct RecordingInfo {
  std::string scenario;
  std::uint32_t control_period_us = 10000;
  std::uint32_t vision_period_us = 40000;
};

/// One partition's stream: the calls of the current group and the outputs of the current step.
class RecordStream {
 public:
  RecordStream(const std::string& calls_path, const std::string& out_path);
  hal::replay::ByteWriter& call(hal::replay::Op op);  ///< starts a call record
  hal::replay::OutputRecord& out() { return out_; }
  /// Starts group `index` (the previous one must be closed).
  void open(std::uint32_t index, TimeUs t, std::uint32_t control_before);
  /// Writes the group and its output record.
  void close();
  bool is_open() const { return open_; }
  std::uint32_t groups() const { return groups_; }
  std::uint32_t max_group_bytes() const { return max_bytes_; }

 private:
  std::ofstream calls_file_, out_file_;
  std::vector<std::uint8_t> calls_buf_, out_buf_;
  hal::replay::ByteWriter calls_;
  hal::replay::OutputRecord out_;
  hal::replay::GroupHeader header_{};
  bool open_ = false;
  std::uint32_t groups_ = 0;
  std::uint32_t max_bytes_ = 0;
  std::string path_;
};

class RecordingBundle;  // the seven decorated devices (io_recorder.cpp)

class IoRecorder {
 public:
  /// Creates `dir` and its files; `inner` is the emulator's bundle. The program and the skill
  /// parameters in effect now are written with the configuration.
  IoRecorder(const std::string& dir, hal::Hal& inner, const partitions::FirmwareConfig& config,
             const partitions::DeviceConfig& devices, const RecordingInfo& info);
  ~IoRecorder();

  hal::Hal& control_hal();
  hal::Hal& vision_hal();

  void begin_control(TimeUs t);
  void end_control(const partitions::ControlPartition& control);
  void begin_vision(TimeUs t);
  void end_vision(const partitions::VisionPartition& vision);
  /// Closes the streams and writes setup.bin (idempotent).
  void finish();

  std::uint32_t control_steps() const { return control_steps_; }
  std::uint32_t vision_steps() const { return vision_steps_; }

 private:
  void close_construction(RecordStream& s);

  std::string dir_;
  const partitions::FirmwareConfig& config_;
  const partitions::DeviceConfig& devices_;
  RecordingInfo info_;
  std::vector<std::uint8_t> skill_parameters_;
  RecordStream control_stream_;
  RecordStream vision_stream_;
  std::unique_ptr<RecordingBundle> control_;
  std::unique_ptr<RecordingBundle> vision_;
  std::uint32_t control_steps_ = 0;
  std::uint32_t vision_steps_ = 0;
  bool finished_ = false;
};

}  // namespace visforce::emu::pil
