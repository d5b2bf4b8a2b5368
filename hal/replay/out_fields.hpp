#pragma once
// The outputs of a replayed (or recorded) step, as the comparer reads them
// (tools/scripts/pil_compare.py, docs/timing.md "Processor in the loop").
//
// An output file (control_out.bin, vision_out.bin) is an OutputHeader, the NUL-terminated names
// of the fields (index = OutField value), then one record per group:
//
//   u32 kRecordMagic, u32 group index, i64 t_us, u32 value count,
//   count × (u16 field, u8 kind, u8 0, 8-byte value)   kind 0: i64, kind 1: f64
//
// The values of a record come in the order the step produced them: the HAL outputs as they were
// called (CAN frames sent, drive volts, relays, watchdog kicks, ...), then the partition's
// published state (ControlRecord, VisionResult), then the replay's own checks. Integers must be
// equal; doubles equal to the bit, or within the comparer's stated tolerance.

#include <cstddef>
#include <cstdint>

#include "replay/io_format.hpp"

namespace visforce::partitions {
class ControlPartition;
class VisionPartition;
}  // namespace visforce::partitions

namespace visforce::hal::replay {

#define VISFORCE_REPLAY_OUT_FIELDS(X)                                                                   \
  X(can_send_id) X(can_send_len) X(can_send_data) X(can_send_deadline) X(can_send_status)              \
  X(can_filter_id) X(can_filter_mask) X(analog_volts) X(dio_enable) X(dio_brake) X(watchdog_kick)      \
  X(frame_release_save)                                                                                \
  X(c_steps) X(c_phase) X(c_reason) X(c_subtask) X(c_skill) X(c_q) X(c_abs_tf) X(c_abs_ee)             \
  X(c_tf_rel_angle) X(c_W_tf_raw) X(c_W_tf) X(c_V_tf_cmd) X(c_feedforward) X(c_feedforward_mask)       \
  X(c_dir_type) X(c_dir_form) X(c_flags) X(c_ee_omega_z) X(c_path_length) X(c_relative_distance)       \
  X(c_vision_generation) X(c_vision_age) X(c_vision_read) X(c_drive_state) X(c_force_status)           \
  X(c_solve_status) X(c_joint_scale) X(c_event_code) X(c_event_value)                                  \
  X(v_steps) X(v_published) X(v_idle) X(v_sequence) X(v_frame_sequence) X(v_exposure) X(v_completed)   \
  X(v_subtask) X(v_skill) X(v_mode) X(v_status) X(v_feature) X(v_feature_valid) X(v_feedforward)       \
  X(v_feedforward_valid) X(v_contour_valid) X(v_contour_scan) X(v_contour_found) X(v_contour_x_p)      \
  X(v_contour_theta) X(v_contour_x_cam) X(v_contour_z_cam) X(v_path_valid) X(v_path_index) X(v_path_x) \
  X(v_path_y) X(v_path_theta) X(v_path_s) X(v_curvature_valid) X(v_curvature) X(v_matched_index)       \
  X(v_corner_state) X(v_corner) X(v_scan_lines) X(v_pixels) X(v_payload)                               \
  X(replay_mismatches) X(pil_late)

enum class OutField : std::uint16_t {
#define VISFORCE_X(name) name,
  VISFORCE_REPLAY_OUT_FIELDS(VISFORCE_X)
#undef VISFORCE_X
  count
};
const char* to_string(OutField f);

/// One step's outputs, in a caller-owned buffer (12 bytes per value plus 20).
class OutputRecord {
 public:
  static constexpr std::size_t kRecordHeaderBytes = 20;
  static constexpr std::size_t kValueBytes = 12;

  OutputRecord(std::uint8_t* buffer, std::size_t capacity) : buf_(buffer), cap_(capacity), w_(buffer, capacity) {}
  /// Starts the record of group `index` at `t_us` (drops what was there).
  void begin(std::uint32_t index, std::int64_t t_us);
  void put_i(OutField f, std::int64_t v);
  void put_f(OutField f, double v);
  /// The finished record (count filled in); its bytes are data()[0, size()).
  void finish();
  const std::uint8_t* data() const { return w_.data(); }
  std::size_t size() const { return w_.size(); }
  bool overflow() const { return w_.overflow(); }
  std::uint32_t values() const { return count_; }

 private:
  std::uint8_t* buf_;
  std::size_t cap_;
  ByteWriter w_;
  std::uint32_t count_ = 0;
};

/// The file header: magic, version, field count, and the names (written by write_output_header).
/// Returns the bytes written into `buffer` (0 when it is too small).
std::size_t write_output_header(std::uint8_t* buffer, std::size_t capacity);

// The HAL outputs, shared by the recorder (host) and the replay HAL (firmware side).
void put_can_send(OutputRecord& out, const CanFrame& f, TimeUs deadline_us, HalStatus status);
void put_can_filters(OutputRecord& out, const CanFilter* filters, std::size_t count);

/// The control partition's published state after a step.
void put_control_state(OutputRecord& out, const partitions::ControlPartition& control);
/// The vision partition's published state after a step.
void put_vision_state(OutputRecord& out, const partitions::VisionPartition& vision);

}  // namespace visforce::hal::replay
