#pragma once
// Feeds an arbitrary byte string to the SCHUNK protocol decoders and driver as a sequence of CAN
// frames and driver calls, checking invariants that must hold for any input. Shared by the
// libFuzzer target (test/fuzz/fuzz_schunk_frames.cpp) and the seeded unit test that runs random
// and mutated sequences under the normal presets. Header-only; links visforce_hal_schunk.
//
// Input format (every byte string is valid; missing bytes read as 0):
//   byte 0        options: bit 0 run a valid start-up first (so frames reach the running phase),
//                 bit 1 enable the stuck-gauge check, bit 2 port reports bus-off
//   then commands, one byte c each:
//     c & 3 == 0  a frame follows: flags, id_hi, id_lo, len, data[min(len, 8)]
//                 flags bit 0 EFF, bit 1 RTR, bit 2 ERR, bit 3 force the id into the sensor's block
//     c & 3 == 1  poll(now)
//     c & 3 == 2  cycle(now)
//     c & 3 == 3  advance time by (c >> 2) · 211 µs

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <deque>

#include "schunk/driver.hpp"

namespace visforce::test {

inline void fuzz_check(bool ok, const char* what) {
  if (!ok) {
    std::fprintf(stderr, "schunk fuzz invariant violated: %s\n", what);
    std::abort();
  }
}

/// A CanPort that delivers scripted frames and, when asked, answers requests like a sensor.
class ScriptPort final : public hal::CanPort {
 public:
  bool auto_answer = false;
  bool report_bus_off = false;
  TimeUs now = 0;
  std::deque<hal::CanFrame> rx;
  std::uint32_t sent = 0;

  hal::HalStatus send(const hal::CanFrame& f, TimeUs) override {
    ++sent;
    if (auto_answer) answer(f);
    return hal::HalStatus::ok;
  }
  hal::HalStatus receive(hal::CanFrame& out) override {
    if (rx.empty()) return hal::HalStatus::empty;
    out = rx.front();
    rx.pop_front();
    return hal::HalStatus::ok;
  }
  hal::HalStatus set_filters(const hal::CanFilter*, std::size_t) override { return hal::HalStatus::ok; }
  hal::CanBusState state() const override {
    return report_bus_off ? hal::CanBusState::bus_off : hal::CanBusState::error_active;
  }
  hal::CanStats stats() const override { return {}; }

  void push(hal::CanFrame f) {
    f.timestamp_us = now;
    rx.push_back(f);
  }

 private:
  void answer(const hal::CanFrame& req) {
    namespace sk = hal::schunk;
    const auto r = sk::decode_request(0x20, req);
    if (!r) return;
    switch (r->opcode) {
      case sk::Opcode::read_firmware_version: push(sk::reply_firmware_version(0x20, {1, 2, 3})); break;
      case sk::Opcode::read_serial: push(sk::reply_serial(0x20, "FUZZ0001")); break;
      case sk::Opcode::set_active_calibration: push(sk::reply_active_calibration(0x20, r->arg)); break;
      case sk::Opcode::read_unit_codes: push(sk::reply_unit_codes(0x20, {2, 3})); break;
      case sk::Opcode::read_counts_per_unit: push(sk::reply_counts_per_unit(0x20, {1000, 1000})); break;
      case sk::Opcode::read_matrix_row: {
        float row[6] = {};
        row[r->arg] = 50.0f;
        for (const auto& f : sk::reply_matrix_row(0x20, row)) push(f);
        break;
      }
      case sk::Opcode::read_adc_voltage: push(sk::reply_adc_voltage(0x20, 1000)); break;
      default: break;
    }
  }
};

class ByteReader {
 public:
  ByteReader(const std::uint8_t* d, std::size_t n) : d_(d), n_(n) {}
  bool done() const { return i_ >= n_; }
  std::uint8_t next() { return i_ < n_ ? d_[i_++] : 0; }

 private:
  const std::uint8_t* d_;
  std::size_t n_;
  std::size_t i_ = 0;
};

/// Every decoder on one frame; whatever decodes must encode back to the same bytes.
inline void check_decoders(const hal::CanFrame& f) {
  namespace sk = hal::schunk;
  const std::uint8_t b = 0x20;
  auto same = [&f](const hal::CanFrame& g, const char* what) { fuzz_check(hal::same_frame(f, g), what); };
  if (const auto r = sk::decode_firmware_version(b, f)) same(sk::reply_firmware_version(b, *r), "firmware round trip");
  if (const auto r = sk::decode_active_calibration(b, f)) same(sk::reply_active_calibration(b, *r), "calibration round trip");
  if (const auto r = sk::decode_counts_per_unit(b, f)) same(sk::reply_counts_per_unit(b, *r), "counts round trip");
  if (const auto r = sk::decode_unit_codes(b, f)) same(sk::reply_unit_codes(b, *r), "units round trip");
  if (const auto r = sk::decode_adc_voltage(b, f)) same(sk::reply_adc_voltage(b, *r), "adc round trip");
  if (const auto r = sk::decode_set_base_id(b, f)) same(sk::reply_set_base_id(b, *r), "base id round trip");
  if (const auto r = sk::decode_set_bit_rate(b, f)) same(sk::reply_set_bit_rate(b, *r), "bit rate round trip");
  if (const auto r = sk::decode_serial(b, f)) {
    fuzz_check(std::strlen(r->text) <= 8, "serial length");
  }
  if (const auto r = sk::decode_matrix_part(b, f)) {
    float row[6] = {};
    row[2 * r->part] = r->values[0];
    row[2 * r->part + 1] = r->values[1];
    same(sk::reply_matrix_row(b, row)[r->part], "matrix round trip");
  }
  if (const auto r = sk::decode_gauges_first(b, f)) {
    sk::GaugeReading g;
    g.status = r->status;
    g.gauges = {r->sg0, 0, r->sg2, 0, r->sg4, 0};
    same(sk::reply_gauges(b, g)[0], "gauge frame 0 round trip");
  }
  if (const auto r = sk::decode_gauges_second(b, f)) {
    sk::GaugeReading g;
    g.gauges = {0, r->sg1, 0, r->sg3, 0, r->sg5};
    same(sk::reply_gauges(b, g)[1], "gauge frame 1 round trip");
  }
  (void)sk::decode_request(b, f);
}

struct FuzzOutcome {
  hal::schunk::SchunkStatus status = hal::schunk::SchunkStatus::not_started;
  std::uint32_t samples = 0;
  bool running = false;
};

inline FuzzOutcome run_schunk_frames(const std::uint8_t* data, std::size_t size) {
  namespace sk = hal::schunk;
  ByteReader in(data, size);
  const std::uint8_t options = in.next();
  ScriptPort port;
  sk::DriverConfig cfg;
  if (options & 2u) cfg.stuck_gauge_cycles = 5;
  sk::SchunkDriver driver(port, cfg);

  port.auto_answer = (options & 1u) != 0;
  driver.start(port.now);
  if (port.auto_answer) {
    for (int i = 0; i < 40 && !driver.running(); ++i) {
      port.now += 1000;
      driver.poll(port.now);
    }
    fuzz_check(driver.running(), "valid start-up reaches the running phase");
    port.auto_answer = false;
  }
  port.report_bus_off = (options & 4u) != 0;

  while (!in.done()) {
    const std::uint8_t c = in.next();
    switch (c & 3u) {
      case 0: {
        const std::uint8_t flags = in.next();
        std::uint32_t id = (static_cast<std::uint32_t>(in.next()) << 8) | in.next();
        hal::CanFrame f;
        if (flags & 8u) id = 0x200u | (id & 0xFu);
        f.can_id = (flags & 1u) ? ((id | (static_cast<std::uint32_t>(in.next()) << 16)) & hal::kCanEffMask) | hal::kCanEffFlag
                                : id & hal::kCanSffMask;
        if (flags & 2u) f.can_id |= hal::kCanRtrFlag;
        if (flags & 4u) f.can_id |= hal::kCanErrFlag;
        const std::uint8_t len = in.next() & 0x0Fu;  // lengths 9..15 too: no backend delivers them,
        f.len = len;                                  // but nothing may read past data[7]
        for (std::uint8_t i = 0; i < len && i < 8; ++i) f.data[i] = in.next();
        check_decoders(f);
        port.push(f);
        break;
      }
      case 1: driver.poll(port.now); break;
      case 2: driver.cycle(port.now); break;
      default: port.now += static_cast<TimeUs>(c >> 2) * 211; break;
    }
  }
  driver.cycle(port.now + 100'000);

  const sk::FtSample s = driver.latest(port.now + 100'000);
  fuzz_check(std::strcmp(sk::to_string(s.status), "unknown_schunk_status") != 0, "status has a name");
  if (s.valid()) {
    for (int i = 0; i < 6; ++i) fuzz_check(std::isfinite(s.W_fs(i)) && std::isfinite(s.W_fs_raw(i)), "finite wrench");
    fuzz_check(s.clipped_gauges == 0 && s.saturated_axes == 0, "valid sample not saturated");
  }
  fuzz_check(driver.stats().good_samples <= driver.stats().samples, "good samples are samples");
  fuzz_check(port.rx.size() <= size, "driver never invents frames");
  return FuzzOutcome{s.status, driver.stats().samples, driver.running()};
}

}  // namespace visforce::test
