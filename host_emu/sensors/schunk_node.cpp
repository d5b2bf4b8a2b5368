#include "sensors/schunk_node.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>

#include "hal/posix/can_faults.hpp"

namespace visforce::emu {

namespace sk = hal::schunk;

SchunkNodeConfig ft450_45() {
  SchunkNodeConfig c;
  // Inverse of the three-spoke compliance described in the header (counts per unit 1e6, N / N·m).
  SchunkCalibration& si = c.calibrations[0];
  si.present = true;
  si.matrix = {{
      {185.03571f, -1342.1663f, -11364.587f, -1608.8457f, 11193.312f, -1704.5073f},
      {13095.94f, -627.71173f, -6588.1694f, -573.45966f, -6495.0166f, -979.32904f},
      {-608.5155f, 7563.3096f, 487.04294f, 7566.8535f, 47.752693f, 7586.1362f},
      {88.92038f, -30.753868f, -244.75922f, 1089.3491f, 195.59662f, -1165.3291f},
      {-355.28851f, -1304.5192f, 3.9318843f, 638.72998f, 369.69562f, 648.60498f},
      {759.11493f, -64.526321f, 747.72406f, -89.342964f, 745.69287f, -72.332214f},
  }};
  si.counts = {1'000'000u, 1'000'000u};
  si.units = {2, 3};  // N, N-m
  // The same sensor calibrated in lbf and lbf-in: C scaled by the unit sizes, same counts.
  SchunkCalibration& us = c.calibrations[1];
  us = si;
  us.units = {1, 1};
  const double lbf = sk::newtons_per_force_unit(1);
  const double lbf_in_per_nm = 1000.0 / sk::newton_mm_per_torque_unit(1);
  for (std::size_t r = 0; r < 6; ++r) {
    const double k = r < 3 ? 1.0 / lbf : lbf_in_per_nm;
    for (std::size_t col = 0; col < 6; ++col) us.matrix[r][col] = static_cast<float>(si.matrix[r][col] * k);
  }
  c.gauge_offsets = {312, -145, 87, 530, -268, 41};
  c.adc = {32768, 21500, 50120, 32800, 310};
  return c;
}

SchunkNode::SchunkNode(hal::CanPort& port, SchunkNodeConfig config)
    : port_(port), config_(std::move(config)), base_(config_.base_id), active_(config_.active_calibration),
      pending_base_(config_.base_id) {
  if (config_.serial.size() > 8) throw std::invalid_argument("SchunkNode: serial longer than 8 characters");
  select_calibration(active_);
}

void SchunkNode::select_calibration(std::uint8_t index) {
  active_ = index;
  const SchunkCalibration& cal = config_.calibrations[index];
  if (!cal.present) {
    inverse_.setZero();
    unit_scale_.setZero();
    return;
  }
  Mat6 C;
  for (int r = 0; r < 6; ++r) {
    for (int col = 0; col < 6; ++col) C(r, col) = cal.matrix[static_cast<std::size_t>(r)][static_cast<std::size_t>(col)];
  }
  inverse_ = C.inverse();
  const double f = sk::newtons_per_force_unit(cal.units.force);
  const double t = sk::newton_mm_per_torque_unit(cal.units.torque);
  for (int i = 0; i < 6; ++i) {
    unit_scale_(i) = i < 3 ? cal.counts.force / f : cal.counts.torque / t;
  }
}

std::array<std::int16_t, 6> SchunkNode::gauges_for(const Wrench& W_fs) const {
  const Vec6 counts = unit_scale_.cwiseProduct(W_fs);
  const Vec6 sg = inverse_ * counts;
  std::array<std::int16_t, 6> out{};
  const double rail = config_.gauge_rail;
  for (std::size_t i = 0; i < 6; ++i) {
    const double v = std::round(sg(static_cast<int>(i)) + config_.gauge_offsets[i]);
    out[i] = static_cast<std::int16_t>(std::clamp(v, -rail, rail));
  }
  return out;
}

std::array<double, 6> SchunkNode::gauge_delta_for(const Wrench& dW_fs) const {
  const Vec6 sg = inverse_ * unit_scale_.cwiseProduct(dW_fs);
  std::array<double, 6> out{};
  for (std::size_t i = 0; i < 6; ++i) out[i] = sg(static_cast<int>(i));
  return out;
}

std::uint16_t SchunkNode::status_word() const {
  std::uint16_t s = faults_.status_bits;
  if (!config_.calibrations[active_].present) s |= sk::kStatusBadActiveCalibration;
  if (s != 0u) s |= sk::kStatusAnyError;
  return s;
}

void SchunkNode::power_cycle() {
  base_ = pending_base_;
  divisor_ = pending_divisor_;
  pending_.clear();
}

std::optional<TimeUs> SchunkNode::next_event_us() const {
  if (pending_.empty()) return std::nullopt;
  return pending_.front().due_us;
}

void SchunkNode::queue(TimeUs due_us, const hal::CanFrame& f, bool gauges, bool delayed) {
  auto it = std::upper_bound(pending_.begin(), pending_.end(), due_us,
                             [](TimeUs t, const Pending& p) { return t < p.due_us; });
  pending_.insert(it, Pending{due_us, f, gauges, delayed});
}

void SchunkNode::step(TimeUs now) {
  hal::CanFrame f;
  while (port_.receive(f) == hal::HalStatus::ok) {
    if (f.is_error() || !sk::in_block(base_, f)) continue;
    const auto r = sk::decode_request(base_, f);
    if (!r) {
      ++stats_.bad_requests;
      continue;
    }
    ++stats_.requests;
    handle(*r, f.timestamp_us);
  }
  while (!pending_.empty() && pending_.front().due_us <= now) {
    const Pending p = pending_.front();
    pending_.pop_front();
    if (p.gauges) {
      send_gauges(now, p.delayed);
    } else {
      send(p.frame, now);
    }
  }
}

void SchunkNode::handle(const sk::Request& r, TimeUs rx_us) {
  const TimeUs due = rx_us + config_.reply_latency_us;
  switch (r.opcode) {
    case sk::Opcode::read_gauges: queue(due, hal::CanFrame{}, true); break;
    case sk::Opcode::read_matrix_row: {
      const SchunkCalibration& cal = config_.calibrations[active_];
      const auto frames = sk::reply_matrix_row(base_, cal.matrix[r.arg].data());
      for (const auto& fr : frames) queue(due, fr);
      break;
    }
    case sk::Opcode::read_serial: {
      char text[8] = {};
      std::memcpy(text, config_.serial.data(), config_.serial.size());
      queue(due, sk::reply_serial(base_, text));
      break;
    }
    case sk::Opcode::set_active_calibration:
      select_calibration(r.arg);
      queue(due, sk::reply_active_calibration(base_, r.arg));
      break;
    case sk::Opcode::read_counts_per_unit:
      queue(due, sk::reply_counts_per_unit(base_, config_.calibrations[active_].counts));
      break;
    case sk::Opcode::read_unit_codes:
      queue(due, sk::reply_unit_codes(base_, config_.calibrations[active_].units));
      break;
    case sk::Opcode::read_adc_voltage: {
      const std::size_t idx = r.arg == 0 ? 0u : static_cast<std::size_t>(r.arg - 1);
      queue(due, sk::reply_adc_voltage(base_, config_.adc[idx]));
      break;
    }
    case sk::Opcode::reset:
      ++stats_.resets;
      pending_.clear();
      select_calibration(config_.active_calibration);
      break;
    case sk::Opcode::set_base_id:
      pending_base_ = r.arg;
      queue(due, sk::reply_set_base_id(base_, r.arg));
      break;
    case sk::Opcode::set_bit_rate:
      pending_divisor_ = r.arg;
      queue(due, sk::reply_set_bit_rate(base_, r.arg));
      break;
    case sk::Opcode::read_firmware_version:
      queue(due, sk::reply_firmware_version(base_, config_.firmware));
      break;
    case sk::Opcode::gauges_second:
    case sk::Opcode::matrix_second:
    case sk::Opcode::matrix_third: break;  // decode_request never yields these
  }
}

void SchunkNode::send(const hal::CanFrame& f, TimeUs now) {
  // Replies that cannot leave within one control period are pointless to the master.
  if (port_.send(f, now + 10'000) == hal::HalStatus::ok) {
    ++stats_.frames_sent;
  } else {
    ++stats_.send_failures;
  }
}

void SchunkNode::send_gauges(TimeUs now, bool delayed) {
  SchunkFaults& x = faults_;
  if (!delayed) {
    if (x.drop > 0) {
      --x.drop;
      return;
    }
    if (x.delay > 0) {
      --x.delay;
      queue(now + x.delay_us, hal::CanFrame{}, true, true);
      return;
    }
  }
  ++stats_.gauge_replies;

  // Sample the load now.
  const Vec6 counts = unit_scale_.cwiseProduct(wrench_);
  Vec6 sgv = inverse_ * counts;
  std::array<double, 6> sg{};
  for (std::size_t i = 0; i < 6; ++i) sg[i] = sgv(static_cast<int>(i)) + config_.gauge_offsets[i];
  if (noise_) noise_(now, sg);
  if (gauge_fault_) gauge_fault_(now, sg);
  sk::GaugeReading reading;
  const double rail = config_.gauge_rail;
  for (std::size_t i = 0; i < 6; ++i) {
    reading.gauges[i] = static_cast<std::int16_t>(std::clamp(std::round(sg[i]), -rail, rail));
  }
  if (x.stuck_gauge >= 0 && x.stuck_gauge < 6) reading.gauges[static_cast<std::size_t>(x.stuck_gauge)] = x.stuck_value;
  reading.status = status_word();
  auto frames = sk::reply_gauges(base_, reading);

  if (x.wrong_id > 0) {
    --x.wrong_id;
    const std::uint32_t id = x.wrong_id_value != 0 ? x.wrong_id_value : ((static_cast<std::uint32_t>(base_) << 4) | 0xAu);
    for (auto& fr : frames) fr.can_id = id;
  }
  if (x.wrong_dlc > 0) {
    --x.wrong_dlc;
    frames[0].len = x.wrong_dlc_value;
  }
  if (x.corrupt > 0) {
    --x.corrupt;
    frames[0] = hal::posix::crc_error_frame(now, 8, 0);
  }
  if (x.partial > 0) {
    --x.partial;
    send(frames[0], now);
    return;
  }
  if (x.swap_order > 0) {
    --x.swap_order;
    std::swap(frames[0], frames[1]);
  }
  send(frames[0], now);
  send(frames[1], now);
}

}  // namespace visforce::emu
