#include "schunk/protocol.hpp"

#include <bit>
#include <cstring>

namespace visforce::hal::schunk {
namespace {

void put_u16(std::uint8_t* p, std::uint16_t v) {
  p[0] = static_cast<std::uint8_t>(v >> 8);
  p[1] = static_cast<std::uint8_t>(v);
}
void put_u32(std::uint8_t* p, std::uint32_t v) {
  p[0] = static_cast<std::uint8_t>(v >> 24);
  p[1] = static_cast<std::uint8_t>(v >> 16);
  p[2] = static_cast<std::uint8_t>(v >> 8);
  p[3] = static_cast<std::uint8_t>(v);
}
std::uint16_t get_u16(const std::uint8_t* p) {
  return static_cast<std::uint16_t>((static_cast<std::uint16_t>(p[0]) << 8) | p[1]);
}
std::int16_t get_i16(const std::uint8_t* p) { return static_cast<std::int16_t>(get_u16(p)); }
std::uint32_t get_u32(const std::uint8_t* p) {
  return (static_cast<std::uint32_t>(p[0]) << 24) | (static_cast<std::uint32_t>(p[1]) << 16) |
         (static_cast<std::uint32_t>(p[2]) << 8) | static_cast<std::uint32_t>(p[3]);
}

CanFrame frame(std::uint8_t base, Opcode op, std::uint8_t len) {
  CanFrame f;
  f.can_id = can_id(base, op);
  f.len = len;
  return f;
}
CanFrame frame1(std::uint8_t base, Opcode op, std::uint8_t arg) {
  CanFrame f = frame(base, op, 1);
  f.data[0] = arg;
  return f;
}

// The checks every decoder shares: a standard data frame with the expected id and length.
DecodeError check(std::uint8_t base, const CanFrame& f, Opcode op, std::uint8_t len) {
  if (f.is_error()) return DecodeError::error_frame;
  if (f.is_rtr()) return DecodeError::remote_frame;
  if (f.is_extended()) return DecodeError::extended_id;
  if (f.can_id != can_id(base, op)) return DecodeError::wrong_id;
  if (f.len != len) return DecodeError::wrong_dlc;
  return DecodeError::none;
}

}  // namespace

const char* to_string(Opcode op) {
  switch (op) {
    case Opcode::read_gauges: return "read_gauges";
    case Opcode::gauges_second: return "gauges_second";
    case Opcode::read_matrix_row: return "read_matrix_row";
    case Opcode::matrix_second: return "matrix_second";
    case Opcode::matrix_third: return "matrix_third";
    case Opcode::read_serial: return "read_serial";
    case Opcode::set_active_calibration: return "set_active_calibration";
    case Opcode::read_counts_per_unit: return "read_counts_per_unit";
    case Opcode::read_unit_codes: return "read_unit_codes";
    case Opcode::read_adc_voltage: return "read_adc_voltage";
    case Opcode::reset: return "reset";
    case Opcode::set_base_id: return "set_base_id";
    case Opcode::set_bit_rate: return "set_bit_rate";
    case Opcode::read_firmware_version: return "read_firmware_version";
  }
  return "unknown_opcode";
}

const char* to_string(DecodeError e) {
  switch (e) {
    case DecodeError::none: return "none";
    case DecodeError::error_frame: return "error_frame";
    case DecodeError::remote_frame: return "remote_frame";
    case DecodeError::extended_id: return "extended_id";
    case DecodeError::wrong_id: return "wrong_id";
    case DecodeError::wrong_dlc: return "wrong_dlc";
    case DecodeError::bad_value: return "bad_value";
  }
  return "unknown_decode_error";
}

const char* status_bit_name(int bit) {
  switch (bit) {
    case 0: return "watchdog_reset";
    case 1: return "dac_adc_too_high";
    case 2: return "dac_adc_too_low";
    case 3: return "artificial_ground_out_of_range";
    case 4: return "supply_too_high";
    case 5: return "supply_too_low";
    case 6: return "bad_active_calibration";
    case 7: return "eeprom_failure";
    case 8: return "invalid_configuration";
    case 11: return "temperature_too_high";
    case 12: return "temperature_too_low";
    case 14: return "can_bus_error";
    case 15: return "any_error";
    default: return "reserved";
  }
}

GaugeReading combine(const GaugesFirst& a, const GaugesSecond& b) {
  GaugeReading r;
  r.status = a.status;
  r.gauges = {a.sg0, b.sg1, a.sg2, b.sg3, a.sg4, b.sg5};
  return r;
}

double newtons_per_force_unit(std::uint8_t code) {
  constexpr double kLbf = 4.4482216152605;  // N per pound-force (exact definition)
  switch (code) {
    case 1: return kLbf;
    case 2: return 1.0;
    case 3: return 1000.0 * kLbf;
    case 4: return 1000.0;
    case 5: return 9.80665;
    case 6: return 9.80665e-3;
    default: return 0.0;
  }
}

double newton_mm_per_torque_unit(std::uint8_t code) {
  constexpr double kLbf = 4.4482216152605;
  switch (code) {
    case 1: return kLbf * 25.4;    // lbf-in
    case 2: return kLbf * 304.8;   // lbf-ft
    case 3: return 1000.0;         // N-m
    case 4: return 1.0;            // N-mm
    case 5: return 9.80665 * 10.0; // kgf-cm
    case 6: return 1.0e6;          // kN-m
    default: return 0.0;
  }
}

std::uint8_t reply_length(Opcode op) {
  switch (op) {
    case Opcode::read_gauges: return 8;
    case Opcode::gauges_second: return 6;
    case Opcode::read_matrix_row:
    case Opcode::matrix_second:
    case Opcode::matrix_third:
    case Opcode::read_serial:
    case Opcode::read_counts_per_unit: return 8;
    case Opcode::set_active_calibration:
    case Opcode::set_base_id:
    case Opcode::set_bit_rate: return 1;
    case Opcode::read_unit_codes:
    case Opcode::read_adc_voltage: return 2;
    case Opcode::read_firmware_version: return 4;
    case Opcode::reset: return 0;
  }
  return 0;
}

// ---- requests ----
CanFrame request_read_gauges(std::uint8_t base) { return frame(base, Opcode::read_gauges, 0); }
CanFrame request_read_matrix_row(std::uint8_t base, std::uint8_t row) {
  return frame1(base, Opcode::read_matrix_row, row);
}
CanFrame request_read_serial(std::uint8_t base) { return frame(base, Opcode::read_serial, 0); }
CanFrame request_set_active_calibration(std::uint8_t base, std::uint8_t index) {
  return frame1(base, Opcode::set_active_calibration, index);
}
CanFrame request_read_counts_per_unit(std::uint8_t base) { return frame(base, Opcode::read_counts_per_unit, 0); }
CanFrame request_read_unit_codes(std::uint8_t base) { return frame(base, Opcode::read_unit_codes, 0); }
CanFrame request_read_adc_voltage(std::uint8_t base, AdcChannel channel) {
  return frame1(base, Opcode::read_adc_voltage, static_cast<std::uint8_t>(channel));
}
CanFrame request_reset(std::uint8_t base) { return frame(base, Opcode::reset, 0); }
CanFrame request_set_base_id(std::uint8_t base, std::uint8_t new_base) {
  return frame1(base, Opcode::set_base_id, new_base);
}
CanFrame request_set_bit_rate(std::uint8_t base, std::uint8_t divisor) {
  return frame1(base, Opcode::set_bit_rate, divisor);
}
CanFrame request_read_firmware_version(std::uint8_t base) {
  return frame(base, Opcode::read_firmware_version, 0);
}

Result<Request, DecodeError> decode_request(std::uint8_t base, const CanFrame& f) {
  if (f.is_error()) return DecodeError::error_frame;
  if (f.is_rtr()) return DecodeError::remote_frame;
  if (f.is_extended()) return DecodeError::extended_id;
  if (!in_block(base, f)) return DecodeError::wrong_id;
  const std::uint8_t op = opcode_of(f.can_id);
  std::uint8_t want = 0;
  switch (op) {
    case 0x0: case 0x5: case 0x7: case 0x8: case 0xC: case 0xF: want = 0; break;
    case 0x2: case 0x6: case 0x9: case 0xD: case 0xE: want = 1; break;
    default: return DecodeError::wrong_id;  // 0x1, 0x3, 0x4 are reply-only; 0xA, 0xB unused
  }
  if (f.len != want) return DecodeError::wrong_dlc;
  Request r;
  r.opcode = static_cast<Opcode>(op);
  r.arg = want ? f.data[0] : 0;
  if (r.opcode == Opcode::read_matrix_row && r.arg >= kMatrixRows) return DecodeError::bad_value;
  if (r.opcode == Opcode::set_active_calibration && r.arg >= kCalibrations) return DecodeError::bad_value;
  if (r.opcode == Opcode::read_adc_voltage && !is_adc_channel(r.arg)) return DecodeError::bad_value;
  if (r.opcode == Opcode::set_base_id && r.arg > kMaxBaseId) return DecodeError::bad_value;
  return r;
}

// ---- replies ----
std::array<CanFrame, 2> reply_gauges(std::uint8_t base, const GaugeReading& reading) {
  std::array<CanFrame, 2> out{frame(base, Opcode::read_gauges, 8), frame(base, Opcode::gauges_second, 6)};
  const auto& g = reading.gauges;
  put_u16(out[0].data + 0, reading.status);
  put_u16(out[0].data + 2, static_cast<std::uint16_t>(g[0]));
  put_u16(out[0].data + 4, static_cast<std::uint16_t>(g[2]));
  put_u16(out[0].data + 6, static_cast<std::uint16_t>(g[4]));
  put_u16(out[1].data + 0, static_cast<std::uint16_t>(g[1]));
  put_u16(out[1].data + 2, static_cast<std::uint16_t>(g[3]));
  put_u16(out[1].data + 4, static_cast<std::uint16_t>(g[5]));
  return out;
}

std::array<CanFrame, 3> reply_matrix_row(std::uint8_t base, const float row[6]) {
  std::array<CanFrame, 3> out{frame(base, Opcode::read_matrix_row, 8), frame(base, Opcode::matrix_second, 8),
                              frame(base, Opcode::matrix_third, 8)};
  for (int part = 0; part < 3; ++part) {
    put_u32(out[part].data + 0, std::bit_cast<std::uint32_t>(row[2 * part]));
    put_u32(out[part].data + 4, std::bit_cast<std::uint32_t>(row[2 * part + 1]));
  }
  return out;
}

CanFrame reply_serial(std::uint8_t base, const char text[8]) {
  CanFrame f = frame(base, Opcode::read_serial, 8);
  std::memcpy(f.data, text, 8);
  return f;
}
CanFrame reply_active_calibration(std::uint8_t base, std::uint8_t index) {
  return frame1(base, Opcode::set_active_calibration, index);
}
CanFrame reply_counts_per_unit(std::uint8_t base, const CountsPerUnit& counts) {
  CanFrame f = frame(base, Opcode::read_counts_per_unit, 8);
  put_u32(f.data, counts.force);
  put_u32(f.data + 4, counts.torque);
  return f;
}
CanFrame reply_unit_codes(std::uint8_t base, const UnitCodes& units) {
  CanFrame f = frame(base, Opcode::read_unit_codes, 2);
  f.data[0] = units.force;
  f.data[1] = units.torque;
  return f;
}
CanFrame reply_adc_voltage(std::uint8_t base, std::uint16_t value) {
  CanFrame f = frame(base, Opcode::read_adc_voltage, 2);
  put_u16(f.data, value);
  return f;
}
CanFrame reply_set_base_id(std::uint8_t base, std::uint8_t new_base) { return frame1(base, Opcode::set_base_id, new_base); }
CanFrame reply_set_bit_rate(std::uint8_t base, std::uint8_t divisor) { return frame1(base, Opcode::set_bit_rate, divisor); }
CanFrame reply_firmware_version(std::uint8_t base, const FirmwareVersion& version) {
  CanFrame f = frame(base, Opcode::read_firmware_version, 4);
  f.data[0] = version.major;
  f.data[1] = version.minor;
  put_u16(f.data + 2, version.build);
  return f;
}

Result<GaugesFirst, DecodeError> decode_gauges_first(std::uint8_t base, const CanFrame& f) {
  if (const DecodeError e = check(base, f, Opcode::read_gauges, 8); e != DecodeError::none) return e;
  GaugesFirst g;
  g.status = get_u16(f.data);
  g.sg0 = get_i16(f.data + 2);
  g.sg2 = get_i16(f.data + 4);
  g.sg4 = get_i16(f.data + 6);
  return g;
}

Result<GaugesSecond, DecodeError> decode_gauges_second(std::uint8_t base, const CanFrame& f) {
  if (const DecodeError e = check(base, f, Opcode::gauges_second, 6); e != DecodeError::none) return e;
  GaugesSecond g;
  g.sg1 = get_i16(f.data);
  g.sg3 = get_i16(f.data + 2);
  g.sg5 = get_i16(f.data + 4);
  return g;
}

Result<MatrixPart, DecodeError> decode_matrix_part(std::uint8_t base, const CanFrame& f) {
  const std::uint8_t op = opcode_of(f.can_id);
  const Opcode expected = (op >= 0x2 && op <= 0x4) ? static_cast<Opcode>(op) : Opcode::read_matrix_row;
  if (const DecodeError e = check(base, f, expected, 8); e != DecodeError::none) return e;
  MatrixPart m;
  m.part = static_cast<std::uint8_t>(op - 0x2);
  m.values[0] = std::bit_cast<float>(get_u32(f.data));
  m.values[1] = std::bit_cast<float>(get_u32(f.data + 4));
  return m;
}

Result<SerialNumber, DecodeError> decode_serial(std::uint8_t base, const CanFrame& f) {
  if (const DecodeError e = check(base, f, Opcode::read_serial, 8); e != DecodeError::none) return e;
  SerialNumber s;
  for (int i = 0; i < 8; ++i) {
    const std::uint8_t c = f.data[i];
    if (c == 0) break;  // shorter serials are NUL-padded
    if (c < 0x20 || c > 0x7E) return DecodeError::bad_value;
    s.text[i] = static_cast<char>(c);
  }
  return s;
}

Result<std::uint8_t, DecodeError> decode_active_calibration(std::uint8_t base, const CanFrame& f) {
  if (const DecodeError e = check(base, f, Opcode::set_active_calibration, 1); e != DecodeError::none) return e;
  if (f.data[0] >= kCalibrations) return DecodeError::bad_value;
  return f.data[0];
}

Result<CountsPerUnit, DecodeError> decode_counts_per_unit(std::uint8_t base, const CanFrame& f) {
  if (const DecodeError e = check(base, f, Opcode::read_counts_per_unit, 8); e != DecodeError::none) return e;
  CountsPerUnit c;
  c.force = get_u32(f.data);
  c.torque = get_u32(f.data + 4);
  if (c.force == 0u || c.torque == 0u) return DecodeError::bad_value;
  return c;
}

Result<UnitCodes, DecodeError> decode_unit_codes(std::uint8_t base, const CanFrame& f) {
  if (const DecodeError e = check(base, f, Opcode::read_unit_codes, 2); e != DecodeError::none) return e;
  UnitCodes u;
  u.force = f.data[0];
  u.torque = f.data[1];
  if (newtons_per_force_unit(u.force) == 0.0 || newton_mm_per_torque_unit(u.torque) == 0.0) {
    return DecodeError::bad_value;
  }
  return u;
}

Result<std::uint16_t, DecodeError> decode_adc_voltage(std::uint8_t base, const CanFrame& f) {
  if (const DecodeError e = check(base, f, Opcode::read_adc_voltage, 2); e != DecodeError::none) return e;
  return get_u16(f.data);
}

Result<std::uint8_t, DecodeError> decode_set_base_id(std::uint8_t base, const CanFrame& f) {
  if (const DecodeError e = check(base, f, Opcode::set_base_id, 1); e != DecodeError::none) return e;
  if (f.data[0] > kMaxBaseId) return DecodeError::bad_value;
  return f.data[0];
}

Result<std::uint8_t, DecodeError> decode_set_bit_rate(std::uint8_t base, const CanFrame& f) {
  if (const DecodeError e = check(base, f, Opcode::set_bit_rate, 1); e != DecodeError::none) return e;
  return f.data[0];
}

Result<FirmwareVersion, DecodeError> decode_firmware_version(std::uint8_t base, const CanFrame& f) {
  if (const DecodeError e = check(base, f, Opcode::read_firmware_version, 4); e != DecodeError::none) return e;
  FirmwareVersion v;
  v.major = f.data[0];
  v.minor = f.data[1];
  v.build = get_u16(f.data + 2);
  return v;
}

}  // namespace visforce::hal::schunk
