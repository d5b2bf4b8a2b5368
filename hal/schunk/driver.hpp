#pragma once
// Driver of the SCHUNK FT 450/45 (ATI NETCANOEM) force/torque sensor on a CanPort.
//
// Start-up reads the firmware version and serial number, selects the active calibration, then
// reads what belongs to that calibration (unit codes, counts per unit, the 6×6 matrix row by row)
// and optionally the diagnostic ADC voltages. Running, it keeps one gauge request per control
// cycle in flight and turns each complete reply into a wrench
//     W = G · (sg − bias),   G = diag(u) · C,
// where C is the sensor's matrix, u divides the force rows by counts-per-force and the torque rows
// by counts-per-torque and converts the sensor units to N and N·mm, and `bias` is the software tare
// in gauge counts (facts: ati-netcanoem.md, "Gauges to wrench").
//
// Every way a cycle can go wrong ends in a named SchunkStatus and a counter (docs/hal.md lists the
// state machine and thresholds). A sample never pretends to be fresh: it carries the receive time
// of its reply, its age at the time it is read, and the status of the latest cycle.
//
// Usage per control period (`cycle`): the reply to the request sent in the previous cycle is taken,
// then the next request goes out. Callers that want the reply within the same period use
// `request()` at the start of the period and `poll()` later.
//
// No allocation, no OS: this file builds under the firmware rules.

#include <array>
#include <cstdint>

#include "core/types.hpp"
#include "schunk/protocol.hpp"
#include "visforce/hal/can_port.hpp"

namespace visforce::hal::schunk {

enum class SchunkStatus : std::uint8_t {
  ok = 0,
  not_started,           ///< start() not called yet
  starting,              ///< start-up sequence in progress
  sensor_reset,          ///< reset sent after a CAN-bus-error status; waiting to start again
  startup_timeout,       ///< a start-up request got no valid reply after all retries
  calibration_rejected,  ///< the sensor echoed a different calibration index
  unsupported_units,     ///< unit codes the driver cannot convert to N and N·mm
  invalid_calibration,   ///< counts per unit zero, or a matrix entry not finite
  reply_timeout,         ///< no frame of the gauge reply before its deadline
  partial_reply,         ///< only the first gauge frame arrived before the deadline
  out_of_order,          ///< gauge frames out of protocol order (second before first, duplicate)
  wrong_dlc,             ///< a reply frame with a length the protocol does not allow
  unexpected_id,         ///< a frame in the sensor's id block that no pending request explains
  bus_error,             ///< error frames (CRC, stuffing, ...) while the reply was due
  bus_off,               ///< the CAN port is bus-off
  tx_failed,             ///< the request could not be sent before its deadline
  sensor_error,          ///< the status word reports an error (bits in FtSample::gauges.status)
  saturated,             ///< a gauge at its rail or a wrench component beyond the rated range
  gauge_stuck,           ///< a gauge unchanged for stuck_gauge_cycles while others moved
  stale,                 ///< the last good sample is older than max_sample_age_us
};

const char* to_string(SchunkStatus s);

/// The start-up steps, in the order the driver runs them.
enum class StartupStep : std::uint8_t {
  firmware_version = 0,
  serial_number,
  set_calibration,
  unit_codes,
  counts_per_unit,
  matrix_rows,   ///< six requests, rows 0..5
  adc_voltages,  ///< five requests: MID_VSG, thermistor, power, DAC, ground
  done,
};

const char* to_string(StartupStep s);

struct DriverConfig {
  std::uint8_t base_id = kDefaultBaseId;
  std::uint8_t calibration = 0;             ///< active calibration to select (0..15)
  TimeUs reply_timeout_us = 5000;           ///< gauge reply deadline after its request
  TimeUs tx_deadline_us = 1000;             ///< a request that cannot leave within this is dropped
  TimeUs startup_reply_timeout_us = 20000;  ///< per start-up request
  std::uint8_t startup_retries = 3;         ///< attempts per start-up request after the first
  TimeUs max_sample_age_us = 15000;         ///< older good samples read as `stale`
  double force_range_n = 450.0;             ///< FT 450/45 rated range, |Fx|, |Fy|, |Fz|
  double torque_range_nmm = 45000.0;        ///< FT 450/45 rated range, |Mx|, |My|, |Mz| (45 N·m)
  std::int16_t gauge_rail_counts = 32000;   ///< |SG| at or above this: the gauge is clipped
  std::uint16_t stuck_gauge_cycles = 0;     ///< 0 disables the stuck-gauge check
  bool reset_on_can_bus_error = true;       ///< send `reset` when status bit 14 is set
  TimeUs reset_recovery_us = 250000;        ///< wait after a reset before starting again
  bool read_adc_at_startup = true;
};

struct SensorInfo {
  FirmwareVersion firmware{};
  SerialNumber serial{};
  std::uint8_t calibration = 0;
  UnitCodes units{};
  CountsPerUnit counts{};
  Mat6 matrix = Mat6::Zero();  ///< C as read (float32 rows widened to double)
  Mat6 gain = Mat6::Zero();    ///< G: gauge counts → [N N N N·mm N·mm N·mm]
  std::array<std::uint16_t, 5> adc{};  ///< MID_VSG, thermistor, power, DAC, ground
};

struct FtSample {
  Wrench W_fs = Wrench::Zero();      ///< tared wrench in the sensor frame (N, N·mm)
  Wrench W_fs_raw = Wrench::Zero();  ///< before the software bias
  GaugeReading gauges{};             ///< status word and SG0..SG5 of the reply
  TimeUs stamp_us = 0;               ///< receive time of the reply's first frame
  TimeUs age_us = 0;                 ///< now − stamp_us when the sample was read
  std::uint32_t sequence = 0;        ///< number of replies decoded so far (0: none yet)
  SchunkStatus status = SchunkStatus::not_started;  ///< outcome of the latest cycle
  std::uint8_t saturated_axes = 0;   ///< bit i: |W_fs_raw(i)| beyond the rated range
  std::uint8_t clipped_gauges = 0;   ///< bit i: SG i at its rail
  /// A fresh, error-free measurement.
  bool valid() const { return status == SchunkStatus::ok; }
};

struct DriverStats {
  std::uint32_t requests = 0;        ///< gauge requests sent
  std::uint32_t samples = 0;         ///< complete gauge replies decoded
  std::uint32_t good_samples = 0;    ///< ... of which status ok
  std::uint32_t reply_timeouts = 0;
  std::uint32_t partial_replies = 0;
  std::uint32_t out_of_order = 0;
  std::uint32_t wrong_dlc = 0;
  std::uint32_t unexpected_id = 0;
  std::uint32_t bus_errors = 0;      ///< cycles lost to bus errors
  std::uint32_t error_frames = 0;    ///< error frames received
  std::uint32_t tx_failures = 0;
  std::uint32_t bus_off = 0;         ///< cycles that found the port bus-off
  std::uint32_t sensor_errors = 0;
  std::uint32_t saturations = 0;
  std::uint32_t stuck_gauges = 0;
  std::uint32_t late_frames = 0;     ///< reply frames from before the request or after its deadline
  std::uint32_t foreign_frames = 0;  ///< frames outside the sensor's id block (ignored)
  std::uint32_t startup_retries = 0;
  std::uint32_t resets = 0;
  /// Cycles that ended in anything but ok.
  std::uint32_t faults() const {
    return reply_timeouts + partial_replies + out_of_order + wrong_dlc + unexpected_id + bus_errors +
           tx_failures + bus_off + sensor_errors + saturations + stuck_gauges;
  }
};

class SchunkDriver {
 public:
  SchunkDriver(CanPort& port, const DriverConfig& config);

  /// Sets the port filters to the sensor's id block and begins the start-up sequence.
  void start(TimeUs now);
  /// One control period: poll(), close the pending exchange, send the next gauge request.
  void cycle(TimeUs now);
  /// Sends a gauge request now (running only); a pending one is closed first.
  void request(TimeUs now);
  /// Drains the port; completes the pending exchange when its reply is whole or its deadline passed.
  void poll(TimeUs now);

  /// The latest sample, aged to `now` (a good sample older than max_sample_age_us reads `stale`).
  FtSample latest(TimeUs now) const;
  SchunkStatus status() const { return sample_.status; }
  bool running() const { return phase_ == Phase::running; }
  StartupStep startup_step() const { return step_; }
  const SensorInfo& info() const { return info_; }
  const DriverStats& stats() const { return stats_; }
  const DriverConfig& config() const { return config_; }

  /// Tares on the mean of the next `samples` good readings (at rest). 0 clears the bias.
  void request_bias(std::uint16_t samples);
  bool bias_pending() const { return bias_remaining_ != 0; }
  const std::array<double, 6>& bias_counts() const { return bias_; }

 private:
  enum class Phase : std::uint8_t { idle, starting, running, resetting, failed };

  struct Exchange {
    bool active = false;
    TimeUs sent_us = 0;
    TimeUs deadline_us = 0;
    bool have_first = false;
    GaugesFirst first{};
    TimeUs first_stamp_us = 0;
    SchunkStatus first_fault = SchunkStatus::ok;
  };

  void handle_running(const CanFrame& f);
  void handle_startup(const CanFrame& f);
  void note_fault(SchunkStatus s);
  void close_exchange();  // the reply did not complete: name the reason
  void finish_cycle(SchunkStatus s);
  void publish(const GaugeReading& reading, TimeUs stamp_us, TimeUs now);
  void send_startup_request(TimeUs now);
  void startup_reply_done(TimeUs now);
  void fail_startup(SchunkStatus s);
  void begin_reset(TimeUs now);
  bool send(const CanFrame& f, TimeUs now);
  void build_gain();

  CanPort& port_;
  DriverConfig config_;
  Phase phase_ = Phase::idle;
  StartupStep step_ = StartupStep::firmware_version;
  std::uint8_t step_index_ = 0;     // matrix row / ADC channel index
  std::uint8_t matrix_parts_ = 0;   // bit mask of the row's frames received
  std::uint8_t attempts_ = 0;
  bool step_pending_ = false;
  TimeUs step_sent_us_ = 0;
  TimeUs step_deadline_us_ = 0;
  TimeUs reset_until_us_ = 0;
  TimeUs poll_now_ = 0;  // `now` of the poll in progress (start-up replies send the next request)
  Exchange ex_{};
  FtSample sample_{};
  SensorInfo info_{};
  DriverStats stats_{};
  std::array<double, 6> bias_{};
  std::array<double, 6> bias_sum_{};
  std::uint16_t bias_remaining_ = 0;
  std::uint16_t bias_total_ = 0;
  std::array<std::int16_t, 6> last_gauges_{};
  std::array<std::uint16_t, 6> unchanged_{};
};

}  // namespace visforce::hal::schunk
