#pragma once
// ATI NETCANOEM protocol of the SCHUNK FT 450/45 force/torque sensor: pure encode and decode
// functions, no state, no I/O. Facts: /shared/facts/ati-netcanoem.md; frame tables: docs/hal.md.
//
//  - Standard 11-bit identifiers: id = (base << 4) | opcode, base ≤ 0x7F. Requests and replies use
//    the same scheme.
//  - Every multi-byte field is big-endian.
//  - The gauge reply is two frames and the gauges are interleaved: frame 0 (opcode 0x0) carries
//    status, SG0, SG2, SG4; frame 1 (opcode 0x1) carries SG1, SG3, SG5.
//  - A matrix row is three frames (opcodes 0x2, 0x3, 0x4) of two IEEE-754 float32 each.
//
// Decoders check everything a frame can get wrong (error or remote frame, extended id, id, DLC)
// and return a DecodeError naming it.

#include <array>
#include <cstdint>

#include "core/status.hpp"
#include "visforce/hal/can_frame.hpp"

namespace visforce::hal::schunk {

enum class Opcode : std::uint8_t {
  read_gauges = 0x0,          ///< request DLC 0; reply frames 0x0 (8 bytes) and 0x1 (6 bytes)
  gauges_second = 0x1,        ///< second gauge reply frame
  read_matrix_row = 0x2,      ///< request DLC 1 (row); reply frames 0x2, 0x3, 0x4
  matrix_second = 0x3,
  matrix_third = 0x4,
  read_serial = 0x5,          ///< reply 8 ASCII bytes
  set_active_calibration = 0x6,  ///< request DLC 1 (index 0..15); reply echoes it
  read_counts_per_unit = 0x7,    ///< reply u32 counts per force, u32 counts per torque
  read_unit_codes = 0x8,         ///< reply force unit, torque unit
  read_adc_voltage = 0x9,        ///< request DLC 1 (channel); reply u16
  reset = 0xC,                   ///< no reply
  set_base_id = 0xD,             ///< request DLC 1; echo; effective after a power cycle
  set_bit_rate = 0xE,            ///< request DLC 1 (divisor); echo; effective after a power cycle
  read_firmware_version = 0xF,   ///< reply major u8, minor u8, build u16
};

const char* to_string(Opcode op);

enum class DecodeError : std::uint8_t {
  none = 0,
  error_frame,   ///< an error frame, not a protocol frame
  remote_frame,  ///< RTR set: the protocol never uses remote frames
  extended_id,   ///< 29-bit identifier: the protocol uses 11-bit ids only
  wrong_id,      ///< not the identifier this decoder expects
  wrong_dlc,     ///< length not the one this frame type has
  bad_value,     ///< a field outside its documented domain (row > 5, unknown channel, ...)
};

const char* to_string(DecodeError e);

constexpr std::uint8_t kMaxBaseId = 0x7F;
constexpr std::uint8_t kDefaultBaseId = 0x20;
constexpr std::uint8_t kCalibrations = 16;
constexpr std::uint8_t kMatrixRows = 6;

constexpr std::uint32_t can_id(std::uint8_t base, Opcode op) {
  return (static_cast<std::uint32_t>(base & kMaxBaseId) << 4) | static_cast<std::uint32_t>(op);
}
constexpr std::uint8_t base_of(std::uint32_t id) { return static_cast<std::uint8_t>((id >> 4) & kMaxBaseId); }
constexpr std::uint8_t opcode_of(std::uint32_t id) { return static_cast<std::uint8_t>(id & 0xFu); }
/// True for a standard data frame in the 16-identifier block of `base`.
constexpr bool in_block(std::uint8_t base, const CanFrame& f) {
  return !f.is_error() && !f.is_extended() && base_of(f.can_id & kCanSffMask) == (base & kMaxBaseId) &&
         (f.can_id & kCanSffMask) == (f.can_id & ~kCanRtrFlag);
}

// ---- status word (first u16 of the gauge reply) ----
constexpr std::uint16_t kStatusWatchdogReset = 1u << 0;
constexpr std::uint16_t kStatusDacAdcTooHigh = 1u << 1;
constexpr std::uint16_t kStatusDacAdcTooLow = 1u << 2;
constexpr std::uint16_t kStatusArtificialGround = 1u << 3;
constexpr std::uint16_t kStatusSupplyTooHigh = 1u << 4;
constexpr std::uint16_t kStatusSupplyTooLow = 1u << 5;
constexpr std::uint16_t kStatusBadActiveCalibration = 1u << 6;
constexpr std::uint16_t kStatusEepromFailure = 1u << 7;
constexpr std::uint16_t kStatusInvalidConfiguration = 1u << 8;
constexpr std::uint16_t kStatusTemperatureTooHigh = 1u << 11;
constexpr std::uint16_t kStatusTemperatureTooLow = 1u << 12;
constexpr std::uint16_t kStatusCanBusError = 1u << 14;
constexpr std::uint16_t kStatusAnyError = 1u << 15;
/// Bits the protocol defines; 9, 10 and 13 are reserved.
constexpr std::uint16_t kStatusDefinedBits = 0xD9FFu;

/// Name of status bit `bit` (0..15): "watchdog_reset", ..., "reserved" for 9, 10, 13.
const char* status_bit_name(int bit);

// ---- decoded payloads ----
struct GaugesFirst {
  std::uint16_t status = 0;
  std::int16_t sg0 = 0, sg2 = 0, sg4 = 0;
};
struct GaugesSecond {
  std::int16_t sg1 = 0, sg3 = 0, sg5 = 0;
};
struct GaugeReading {
  std::uint16_t status = 0;
  std::array<std::int16_t, 6> gauges{};  ///< SG0..SG5 in order
};
/// Puts the interleaved halves back in gauge order SG0..SG5.
GaugeReading combine(const GaugesFirst& a, const GaugesSecond& b);

struct MatrixPart {
  std::uint8_t part = 0;   ///< 0: columns 0-1, 1: columns 2-3, 2: columns 4-5
  float values[2] = {0.0f, 0.0f};
};
struct FirmwareVersion {
  std::uint8_t major = 0;
  std::uint8_t minor = 0;
  std::uint16_t build = 0;
};
struct SerialNumber {
  char text[9] = {};  ///< 8 ASCII bytes, NUL-terminated here
};
struct CountsPerUnit {
  std::uint32_t force = 0;
  std::uint32_t torque = 0;
};
struct UnitCodes {
  std::uint8_t force = 0;   ///< 1 lbf, 2 N, 3 klbf, 4 kN, 5 kgf, 6 gf
  std::uint8_t torque = 0;  ///< 1 lbf-in, 2 lbf-ft, 3 N-m, 4 N-mm, 5 kgf-cm, 6 kN-m
};
enum class AdcChannel : std::uint8_t { mid_vsg = 0, thermistor = 2, power = 3, dac = 4, ground = 5 };
constexpr bool is_adc_channel(std::uint8_t c) { return c == 0 || (c >= 2 && c <= 5); }

/// A request as the sensor sees it (opcode and the optional one-byte argument).
struct Request {
  Opcode opcode = Opcode::read_gauges;
  std::uint8_t arg = 0;
};

// ---- unit codes ----
/// Newtons per sensor force unit; 0 for an unknown code.
double newtons_per_force_unit(std::uint8_t code);
/// N·mm per sensor torque unit; 0 for an unknown code.
double newton_mm_per_torque_unit(std::uint8_t code);
/// Bit rate of a set_bit_rate divisor: 2 Mbit/s / (divisor + 1).
constexpr std::uint32_t bit_rate_of_divisor(std::uint8_t divisor) { return 2'000'000u / (divisor + 1u); }

// ---- requests (master → sensor) ----
CanFrame request_read_gauges(std::uint8_t base);
CanFrame request_read_matrix_row(std::uint8_t base, std::uint8_t row);
CanFrame request_read_serial(std::uint8_t base);
CanFrame request_set_active_calibration(std::uint8_t base, std::uint8_t index);
CanFrame request_read_counts_per_unit(std::uint8_t base);
CanFrame request_read_unit_codes(std::uint8_t base);
CanFrame request_read_adc_voltage(std::uint8_t base, AdcChannel channel);
CanFrame request_reset(std::uint8_t base);
CanFrame request_set_base_id(std::uint8_t base, std::uint8_t new_base);
CanFrame request_set_bit_rate(std::uint8_t base, std::uint8_t divisor);
CanFrame request_read_firmware_version(std::uint8_t base);

/// Decodes a request addressed to `base` (used by the sensor node).
Result<Request, DecodeError> decode_request(std::uint8_t base, const CanFrame& f);

// ---- replies (sensor → master) ----
std::array<CanFrame, 2> reply_gauges(std::uint8_t base, const GaugeReading& reading);
std::array<CanFrame, 3> reply_matrix_row(std::uint8_t base, const float row[6]);
CanFrame reply_serial(std::uint8_t base, const char text[8]);
CanFrame reply_active_calibration(std::uint8_t base, std::uint8_t index);
CanFrame reply_counts_per_unit(std::uint8_t base, const CountsPerUnit& counts);
CanFrame reply_unit_codes(std::uint8_t base, const UnitCodes& units);
CanFrame reply_adc_voltage(std::uint8_t base, std::uint16_t value);
CanFrame reply_set_base_id(std::uint8_t base, std::uint8_t new_base);
CanFrame reply_set_bit_rate(std::uint8_t base, std::uint8_t divisor);
CanFrame reply_firmware_version(std::uint8_t base, const FirmwareVersion& version);

Result<GaugesFirst, DecodeError> decode_gauges_first(std::uint8_t base, const CanFrame& f);
Result<GaugesSecond, DecodeError> decode_gauges_second(std::uint8_t base, const CanFrame& f);
/// One of the three frames of a matrix row reply (opcode 0x2, 0x3 or 0x4).
Result<MatrixPart, DecodeError> decode_matrix_part(std::uint8_t base, const CanFrame& f);
Result<SerialNumber, DecodeError> decode_serial(std::uint8_t base, const CanFrame& f);
Result<std::uint8_t, DecodeError> decode_active_calibration(std::uint8_t base, const CanFrame& f);
Result<CountsPerUnit, DecodeError> decode_counts_per_unit(std::uint8_t base, const CanFrame& f);
Result<UnitCodes, DecodeError> decode_unit_codes(std::uint8_t base, const CanFrame& f);
Result<std::uint16_t, DecodeError> decode_adc_voltage(std::uint8_t base, const CanFrame& f);
Result<std::uint8_t, DecodeError> decode_set_base_id(std::uint8_t base, const CanFrame& f);
Result<std::uint8_t, DecodeError> decode_set_bit_rate(std::uint8_t base, const CanFrame& f);
Result<FirmwareVersion, DecodeError> decode_firmware_version(std::uint8_t base, const CanFrame& f);

/// The length a reply frame of `op` must have (gauges: 8 / 6, matrix 8, serial 8, ...).
std::uint8_t reply_length(Opcode op);

}  // namespace visforce::hal::schunk
