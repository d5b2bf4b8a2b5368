#pragma once
// The low-priority writer (docs/emulator.md, "Outputs"): drains the partitions' telemetry rings
// (ControlRecord, VisionRecord), the world's truth ring and the CAN tap's ring into
// control.csv, vision.csv, path.csv, world.csv and can.log, the partitions' timing and safety
// events into events.log, and accumulates what summary.json
// reports. The partitions only ever push into the rings; a full ring drops and counts, and the
// drops appear in the summary as log.records_dropped.
// With --frames it hands every vision record on to a FrameLog (frame_log.hpp).

#include <cstdint>
#include <deque>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

#include "hal/posix/candump.hpp"
#include "partitions/messages.hpp"
#include "rt/spsc_ring.hpp"
#include "runner/firmware_setup.hpp"
#include "runner/scenario.hpp"
#include "runner/world.hpp"

namespace visforce::emu {

/// The truth at a control tick (world.csv).
struct WorldRecord {
  TimeUs t_us = 0;
  Vec3 tool = Vec3::Zero();          ///< actual tool centre (abs)
  Vec3 tool_nominal = Vec3::Zero();  ///< undeflected
  Vec3 cam = Vec3::Zero();           ///< actual camera origin
  Vec3 axis_point = Vec3::Zero();    ///< optical axis on the work plane
  Vec3 F_abs = Vec3::Zero();         ///< true contact force on the robot
  double normal_force = 0.0;         ///< lateral contact: along the contour normal
  double tangential_force = 0.0;
  double path_error_mm = 0.0;        ///< actual tool centre off the true offset path
  double contact_s = 0.0;            ///< arc length of the contact point on the outline
  double kappa_path = 0.0;           ///< curvature of the true tool-centre path there (1/mm)
  bool lateral = false;
  bool vertical = false;
  bool powered = false;
};

inline constexpr std::uint32_t kWorldLogCapacity = 256;
/// The window of the true speed's min and max in summary.json (speed.*): 5 control ticks.
inline constexpr TimeUs kSpeedWindowUs = 50'000;
inline constexpr std::uint32_t kCanLogCapacity = 1024;

struct CanLogRecord {
  hal::CanFrame frame{};
};

/// Streaming statistics of a series.
struct SeriesStats {
  std::uint64_t n = 0;
  double sum = 0.0, max = 0.0;
  void add(double x) {
    if (n == 0 || x > max) max = x;
    sum += x;
    ++n;
  }
  double mean() const { return n ? sum / static_cast<double>(n) : 0.0; }
};

/// Timing events of one partition (events.log).
struct EventCounts {
  std::uint64_t overruns = 0;
  std::uint64_t deadline_misses = 0;  ///< deadline_miss events (judge = deadline)
  std::uint64_t level_changes = 0;
  double degraded_at_s = -1.0;   ///< first change to degraded (-1: never)
  double safe_stop_at_s = -1.0;  ///< first change to safe_stop (-1: never)
};

struct RunStats {
  // control
  std::uint64_t control_records = 0;
  // main subtask, measured (the firmware's filtered force in tf)
  std::uint64_t main_samples = 0;
  double force_sum = 0.0, force_err2 = 0.0, force_max_abs_err = 0.0, force_min = 0.0, force_max = 0.0;
  double magnitude_min = 0.0, magnitude_max = 0.0;  ///< |F| of the main subtask (N)
  double contact_lost_s = 0.0;
  double distance_mm = 0.0;
  double main_start_s = -1.0, main_end_s = -1.0;
  // vision
  std::uint64_t vision_records = 0, vision_results = 0, scan_failures = 0, no_pose = 0;
  std::uint64_t path_entries = 0;
  // truth, main subtask
  double truth_contact_lost_s = 0.0, truth_max_normal_force = 0.0;
  double truth_path_max_err = 0.0, truth_path_err2 = 0.0;
  std::uint64_t truth_samples = 0;
  // true tool-centre speed, main subtask: distance over every control tick of it, and the
  // slowest and fastest speed over a 50 ms window (kSpeedWindowUs)
  double truth_distance_mm = 0.0;
  double speed_min_mm_s = 0.0, speed_max_mm_s = 0.0;
  std::uint64_t speed_samples = 0;
  // path matching (logged path vs corrected tool path, Fig. 6.10 bottom)
  std::uint64_t match_samples = 0;
  double match_max = 0.0, match_rms = 0.0;
  // timing and safety events
  EventCounts control_events, vision_events;
  std::uint64_t trips = 0;
  std::uint64_t vision_stale_events = 0;
  std::string trip_description;  ///< describe() of the first trip
  // drops
  std::uint64_t dropped = 0;
  partitions::ControlRecord last_control{};
};

class FrameLog;

/// Writes v with `precision` (0..9) decimals at p and returns the end: the same text as
/// std::to_chars(p, end, v, std::chars_format::fixed, precision) (the exact binary value rounded
/// to the nearest multiple of 10^-precision, ties to even), several times faster for |v| < 1e9;
/// to_chars(p, p + 64, ...) itself beyond that, as the recorder always did (|v| < 1e60 fits).
/// v finite.
char* write_fixed(char* p, double v, int precision);

class Recorder {
 public:
  Recorder(const std::string& out_dir, const Scenario& s, const FirmwareSetup& f, partitions::Channels& ch);

  rt::SpscRing<WorldRecord, kWorldLogCapacity>& world_ring() { return world_ring_; }
  rt::SpscRing<CanLogRecord, kCanLogCapacity>& can_ring() { return can_ring_; }

  /// Writes everything the rings hold now (the writer thread's loop, or between lockstep steps).
  void drain();
  /// Last drain, the path match, flush and close; the files (written as NAME.part) get their
  /// names only then, so that a reader never sees half a log.
  void finish();

  const RunStats& stats() const { return stats_; }

  /// --frames: every vision record also goes to `frames` (not owned; null: none).
  void attach_frames(FrameLog* frames) { frames_ = frames; }

 private:
  void on_control(const partitions::ControlRecord& r);
  void on_vision(const partitions::VisionRecord& r);
  void on_world(const WorldRecord& r);
  void on_event(const partitions::PartitionEvent& e);
  void match_paths();

  const Scenario& s_;
  const FirmwareSetup& f_;
  partitions::Channels& ch_;
  rt::SpscRing<WorldRecord, kWorldLogCapacity> world_ring_;
  rt::SpscRing<CanLogRecord, kCanLogCapacity> can_ring_;
  std::string dir_;
  std::ofstream control_, vision_, path_, world_, can_, events_;
  hal::posix::CandumpWriter candump_;
  RunStats stats_{};
  double control_dt_s_ = 0.01;
  std::vector<TimeUs> main_times_;                 // control ticks in the main subtask
  std::deque<std::pair<TimeUs, Vec3>> speed_window_;  // main subtask's tool centres, last 50 ms
  Vec3 last_tool_ = Vec3::Zero();                  // the previous world record's tool centre
  bool have_last_tool_ = false;
  std::vector<Vec2> tool_corrected_;               // (6.15)/(6.16) estimates in the main subtask
  std::vector<Vec2> logged_path_;
  std::string line_;
  FrameLog* frames_ = nullptr;
};

}  // namespace visforce::emu
