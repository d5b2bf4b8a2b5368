#pragma once
// SchunkNode: a test double of the SCHUNK FT 450/45 force/torque sensor that speaks the real ATI
// NETCANOEM protocol on any hal::CanPort (the in-process bus of the lockstep emulator, the
// Unix-socket virtual bus, SocketCAN). It answers every opcode like the sensor does, turns an
// applied wrench into strain-gauge counts through the inverse of its calibration matrix, clips
// the gauges at the ADC rail, and offers hooks for fault injection and gauge noise.
//
// The default calibration (ft450_45()) is modelled on a three-spoke sensor body: each spoke carries
// one gauge for in-plane bending (SG0, SG2, SG4: Fx, Fy, Mz) and one for out-of-plane bending
// (SG1, SG3, SG5: Fz, Mx, My), plus 1.1–2.7 % cross-coupling, scaled so that the rated single-axis
// loads (450 N, 45 N·m) use 20 000–23 000 of the ±32 767 gauge counts. Its matrix is the inverse of
// that compliance, in sensor units N and N·m with 1 000 000 counts per unit (docs/hal.md).
//
// Timing: a request is answered `reply_latency_us` after it was received; replies are sent from
// step(), which the caller runs with the bus's time.

#include <array>
#include <cstdint>
#include <deque>
#include <functional>
#include <optional>
#include <string>

#include "core/types.hpp"
#include "schunk/protocol.hpp"
#include "visforce/hal/can_port.hpp"

namespace visforce::emu {

struct SchunkCalibration {
  bool present = false;  ///< selecting an empty slot sets status bit 6 (bad active calibration)
  std::array<std::array<float, 6>, 6> matrix{};  ///< C, rows Fx Fy Fz Tx Ty Tz
  hal::schunk::CountsPerUnit counts{};
  hal::schunk::UnitCodes units{};
};

struct SchunkNodeConfig {
  std::uint8_t base_id = hal::schunk::kDefaultBaseId;
  std::string serial = "FT45045A";  ///< up to 8 ASCII characters
  hal::schunk::FirmwareVersion firmware{3, 4, 1017};
  std::array<SchunkCalibration, hal::schunk::kCalibrations> calibrations{};
  std::uint8_t active_calibration = 0;
  std::array<std::int16_t, 6> gauge_offsets{};  ///< gauge counts at zero load
  std::int16_t gauge_rail = 32767;              ///< ADC clips |SG| here
  TimeUs reply_latency_us = 150;
  std::array<std::uint16_t, 5> adc{};  ///< MID_VSG, thermistor, power, DAC, ground (raw counts)
};

/// The FT 450/45 as documented in docs/hal.md: calibration 0 in N / N·m, calibration 1 the same
/// sensor in lbf / lbf-in (as sensors ship with several calibrations), the rest empty.
SchunkNodeConfig ft450_45();

/// One-shot faults apply to the next N gauge replies (counters count down); the others persist
/// until cleared.
struct SchunkFaults {
  int drop = 0;             ///< no reply at all
  int delay = 0;            ///< reply `delay_us` late
  TimeUs delay_us = 20000;
  int corrupt = 0;          ///< first frame destroyed on the wire: a CRC error frame instead
  int wrong_id = 0;         ///< reply on `wrong_id_value` instead of the protocol ids
  std::uint32_t wrong_id_value = 0;  ///< 0: base | 0xA (an opcode the protocol never uses)
  int wrong_dlc = 0;        ///< first frame sent with `wrong_dlc_value` bytes
  std::uint8_t wrong_dlc_value = 7;
  int swap_order = 0;       ///< second frame sent before the first
  int partial = 0;          ///< only the first frame
  std::uint16_t status_bits = 0;  ///< ORed into every status word (bit 15 added when nonzero)
  int stuck_gauge = -1;     ///< gauge index frozen at `stuck_value` (−1: none)
  std::int16_t stuck_value = 32767;
};

struct SchunkNodeStats {
  std::uint32_t requests = 0;         ///< valid requests received
  std::uint32_t bad_requests = 0;     ///< frames in the block that are not valid requests
  std::uint32_t gauge_replies = 0;
  std::uint32_t frames_sent = 0;
  std::uint32_t send_failures = 0;
  std::uint32_t resets = 0;
};

class SchunkNode {
 public:
  /// Adds noise to the gauge counts (before rounding and clipping) at time `now`.
  using GaugeNoise = std::function<void(TimeUs now, std::array<double, 6>& gauges)>;

  explicit SchunkNode(hal::CanPort& port, SchunkNodeConfig config = ft450_45());

  /// The load on the sensor, in the sensor frame (N, N·mm).
  void set_wrench(const Wrench& W_fs) { wrench_ = W_fs; }
  const Wrench& wrench() const { return wrench_; }

  /// Handles the requests received so far and sends the replies that are due at `now`.
  void step(TimeUs now);
  /// When the next queued reply is due.
  std::optional<TimeUs> next_event_us() const;

  SchunkFaults& faults() { return faults_; }
  void set_gauge_noise(GaugeNoise noise) { noise_ = std::move(noise); }
  /// The emulator's fault injection (host_emu/faults): edits the gauge counts of each gauge
  /// reply after the noise, before rounding and clipping at the rail.
  void set_gauge_fault(GaugeNoise fault) { gauge_fault_ = std::move(fault); }
  /// The gauge counts a load adds (the active calibration's inverse; no offsets, no rounding).
  std::array<double, 6> gauge_delta_for(const Wrench& dW_fs) const;

  /// The gauge counts the sensor reports for a load (offsets, calibration, clipping; no noise).
  std::array<std::int16_t, 6> gauges_for(const Wrench& W_fs) const;
  /// Status word the next gauge reply will carry.
  std::uint16_t status_word() const;

  /// Applies a pending set_base_id / set_bit_rate, as the sensor does after a power cycle.
  void power_cycle();
  std::uint8_t base_id() const { return base_; }
  std::uint8_t active_calibration() const { return active_; }
  std::uint8_t bit_rate_divisor() const { return divisor_; }
  const SchunkNodeConfig& config() const { return config_; }
  const SchunkNodeStats& stats() const { return stats_; }

 private:
  struct Pending {
    TimeUs due_us;
    hal::CanFrame frame;
    bool gauges;   // a gauge reply: sampled from the load when it is due
    bool delayed;  // already held back by the delay fault once
  };
  void handle(const hal::schunk::Request& r, TimeUs rx_us);
  void queue(TimeUs due_us, const hal::CanFrame& f, bool gauges = false, bool delayed = false);
  void send_gauges(TimeUs now, bool delayed);
  void send(const hal::CanFrame& f, TimeUs now);
  void select_calibration(std::uint8_t index);

  hal::CanPort& port_;
  SchunkNodeConfig config_;
  Wrench wrench_ = Wrench::Zero();
  SchunkFaults faults_{};
  GaugeNoise noise_;
  GaugeNoise gauge_fault_;
  std::deque<Pending> pending_;  // sorted by due time
  Mat6 inverse_ = Mat6::Zero();  // C⁻¹ of the active calibration
  Vec6 unit_scale_ = Vec6::Zero();  // N, N·mm → sensor counts (counts per unit / unit size)
  SchunkNodeStats stats_{};
  std::uint8_t base_;
  std::uint8_t active_;
  std::uint8_t divisor_ = 1;  // 1 Mbit/s
  std::uint8_t pending_base_;
  std::uint8_t pending_divisor_ = 1;
};

}  // namespace visforce::emu
