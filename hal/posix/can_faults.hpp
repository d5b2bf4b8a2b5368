#pragma once
// Fault injection shared by the virtual CAN buses (in-process and Unix-socket): what can go wrong
// with a frame, how often, and a small seeded random generator so that a run with the same seed
// injects the same faults on every machine (std:: distributions are not portable; this is).

#include <cstdint>
#include <limits>
#include <string>

#include "visforce/hal/can_frame.hpp"
#include "visforce/hal/clock.hpp"

namespace visforce::hal::posix {

struct CanFaultConfig {
  double drop_rate = 0.0;     ///< frames lost without a trace (receivers get nothing)
  double delay_rate = 0.0;    ///< frames delivered `delay_us` late
  TimeUs delay_us = 0;
  double corrupt_rate = 0.0;  ///< frames destroyed on the wire: receivers get a CRC error frame
  std::uint32_t match_id = 0;    ///< faults apply to frames with (can_id & match_mask) ==
  std::uint32_t match_mask = 0;  ///< (match_id & match_mask); mask 0 = every frame

  bool any() const { return drop_rate > 0.0 || delay_rate > 0.0 || corrupt_rate > 0.0; }
  bool applies_to(const CanFrame& f) const { return (f.can_id & match_mask) == (match_id & match_mask); }
};

/// What the fault injector decided for one frame.
enum class FrameFate : std::uint8_t { deliver, drop, delay, corrupt, wrong_id };

/// A fault of the emulator's fault injection (host_emu/faults, docs/emulator.md): one kind,
/// active in a time window, optionally limited to the frames of one sender, counting what it
/// did. Rules are evaluated in the order they were added, after CanFaultConfig; the first rule
/// that hits decides the frame's fate.
struct CanFaultRule {
  enum class Kind : std::uint8_t {
    drop,      ///< frames lost with probability `rate` (receivers get nothing)
    burst,     ///< `burst_frames` consecutive frames lost from `from_us`, again every `burst_period_us`
    delay,     ///< frames delivered `delay_us` late with probability `rate`
    corrupt,   ///< frames destroyed on the wire with probability `rate` (CRC error frames)
    wrong_id,  ///< frames go out on `wrong_id` instead of their own id with probability `rate`
  };
  Kind kind = Kind::drop;
  double rate = 1.0;
  TimeUs from_us = 0;
  TimeUs to_us = std::numeric_limits<TimeUs>::max();  ///< exclusive
  std::uint64_t max_count = 0;     ///< stop after this many frames (0: no limit)
  TimeUs delay_us = 0;             ///< delay
  std::uint32_t burst_frames = 0;  ///< burst
  TimeUs burst_period_us = 0;      ///< burst: 0 = one burst
  std::uint32_t wrong_id = 0;      ///< wrong_id: the id the frames carry instead
  std::string sender;              ///< only frames sent by the node of this name ("" = any)

  // State, kept by the bus.
  std::uint64_t injected = 0;      ///< frames this rule dropped, delayed, corrupted or re-addressed
  std::uint32_t burst_left = 0;
  TimeUs next_burst_us = -1;       ///< -1: not started

  bool active_at(TimeUs t) const { return t >= from_us && t < to_us && (max_count == 0 || injected < max_count); }
};

/// SplitMix64: tiny, fast, identical everywhere.
class FaultRng {
 public:
  explicit FaultRng(std::uint64_t seed = 1) : state_(seed) {}
  std::uint64_t next() {
    std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  /// Uniform in [0, 1).
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }

  /// Draws the fate of one frame (one draw per frame, so the sequence does not depend on rates).
  FrameFate fate(const CanFaultConfig& c, const CanFrame& f) {
    const double u = uniform();
    if (!c.any() || !c.applies_to(f) || f.is_error()) return FrameFate::deliver;
    if (u < c.drop_rate) return FrameFate::drop;
    if (u < c.drop_rate + c.corrupt_rate) return FrameFate::corrupt;
    if (u < c.drop_rate + c.corrupt_rate + c.delay_rate) return FrameFate::delay;
    return FrameFate::deliver;
  }

 private:
  std::uint64_t state_;
};

/// The error frame a receiving controller reports for a frame that failed its CRC check.
inline CanFrame crc_error_frame(TimeUs t_us, std::uint8_t tec, std::uint8_t rec) {
  CanFrame e;
  e.can_id = kCanErrFlag | kCanErrProt | kCanErrBusError | kCanErrCnt;
  e.len = 8;
  e.data[2] = kCanErrProtForm;
  e.data[3] = kCanErrProtLocCrcSeq;
  e.data[6] = tec;
  e.data[7] = rec;
  e.timestamp_us = t_us;
  return e;
}

}  // namespace visforce::hal::posix
