#include "schunk/driver.hpp"

#include <cmath>

namespace visforce::hal::schunk {
namespace {

// A poll handles at most this many frames, so a flooded bus cannot stretch a control step; what
// is left stays queued in the port for the next poll.
constexpr int kMaxFramesPerPoll = 32;

constexpr AdcChannel kAdcOrder[5] = {AdcChannel::mid_vsg, AdcChannel::thermistor, AdcChannel::power,
                                     AdcChannel::dac, AdcChannel::ground};

}  // namespace

const char* to_string(SchunkStatus s) {
  switch (s) {
    case SchunkStatus::ok: return "ok";
    case SchunkStatus::not_started: return "not_started";
    case SchunkStatus::starting: return "starting";
    case SchunkStatus::sensor_reset: return "sensor_reset";
    case SchunkStatus::startup_timeout: return "startup_timeout";
    case SchunkStatus::calibration_rejected: return "calibration_rejected";
    case SchunkStatus::unsupported_units: return "unsupported_units";
    case SchunkStatus::invalid_calibration: return "invalid_calibration";
    case SchunkStatus::reply_timeout: return "reply_timeout";
    case SchunkStatus::partial_reply: return "partial_reply";
    case SchunkStatus::out_of_order: return "out_of_order";
    case SchunkStatus::wrong_dlc: return "wrong_dlc";
    case SchunkStatus::unexpected_id: return "unexpected_id";
    case SchunkStatus::bus_error: return "bus_error";
    case SchunkStatus::bus_off: return "bus_off";
    case SchunkStatus::tx_failed: return "tx_failed";
    case SchunkStatus::sensor_error: return "sensor_error";
    case SchunkStatus::saturated: return "saturated";
    case SchunkStatus::gauge_stuck: return "gauge_stuck";
    case SchunkStatus::stale: return "stale";
  }
  return "unknown_schunk_status";
}

const char* to_string(StartupStep s) {
  switch (s) {
    case StartupStep::firmware_version: return "firmware_version";
    case StartupStep::serial_number: return "serial_number";
    case StartupStep::set_calibration: return "set_calibration";
    case StartupStep::unit_codes: return "unit_codes";
    case StartupStep::counts_per_unit: return "counts_per_unit";
    case StartupStep::matrix_rows: return "matrix_rows";
    case StartupStep::adc_voltages: return "adc_voltages";
    case StartupStep::done: return "done";
  }
  return "unknown_startup_step";
}

SchunkDriver::SchunkDriver(CanPort& port, const DriverConfig& config) : port_(port), config_(config) {}

void SchunkDriver::start(TimeUs now) {
  const CanFilter block = std_filter(static_cast<std::uint32_t>(config_.base_id & kMaxBaseId) << 4, 0x7F0u);
  port_.set_filters(&block, 1);
  phase_ = Phase::starting;
  step_ = StartupStep::firmware_version;
  step_index_ = 0;
  attempts_ = 0;
  ex_ = Exchange{};
  sample_.status = SchunkStatus::starting;
  send_startup_request(now);
}

void SchunkDriver::cycle(TimeUs now) {
  poll(now);
  if (phase_ == Phase::running) request(now);
}

void SchunkDriver::request(TimeUs now) {
  if (phase_ != Phase::running) return;
  if (ex_.active) close_exchange();
  ex_ = Exchange{};
  if (port_.state() == CanBusState::bus_off) {
    finish_cycle(SchunkStatus::bus_off);
    return;
  }
  if (!send(request_read_gauges(config_.base_id), now)) {
    finish_cycle(port_.state() == CanBusState::bus_off ? SchunkStatus::bus_off : SchunkStatus::tx_failed);
    return;
  }
  ++stats_.requests;
  ex_.active = true;
  ex_.sent_us = now;
  ex_.deadline_us = now + config_.reply_timeout_us;
}

void SchunkDriver::poll(TimeUs now) {
  const Phase phase_at_entry = phase_;
  poll_now_ = now;
  CanFrame f;
  for (int n = 0; n < kMaxFramesPerPoll && port_.receive(f) == HalStatus::ok; ++n) {
    if (f.is_error()) {
      ++stats_.error_frames;
      if (phase_ == Phase::running && ex_.active && f.timestamp_us >= ex_.sent_us &&
          f.timestamp_us <= ex_.deadline_us) {
        note_fault(SchunkStatus::bus_error);
      }
      continue;
    }
    if (!in_block(config_.base_id, f)) {
      ++stats_.foreign_frames;
      continue;
    }
    if (phase_ == Phase::running) {
      handle_running(f);
    } else if (phase_ == Phase::starting) {
      handle_startup(f);
    } else {
      ++stats_.late_frames;
    }
  }
  switch (phase_) {
    case Phase::starting:
      if (step_pending_ && now > step_deadline_us_) {
        if (attempts_ < config_.startup_retries) {
          ++attempts_;
          ++stats_.startup_retries;
          send_startup_request(now);
        } else {
          fail_startup(SchunkStatus::startup_timeout);
        }
      }
      break;
    case Phase::running:
      if (ex_.active && now > ex_.deadline_us) close_exchange();
      break;
    case Phase::resetting:
      if (phase_at_entry != Phase::resetting) break;  // entered in this poll: keep its status
      if (now >= reset_until_us_) {
        start(now);
      } else {
        sample_.status = SchunkStatus::sensor_reset;
      }
      break;
    case Phase::idle:
    case Phase::failed:
      break;
  }
}

FtSample SchunkDriver::latest(TimeUs now) const {
  FtSample s = sample_;
  s.age_us = s.sequence != 0 ? now - s.stamp_us : 0;
  if (s.status == SchunkStatus::ok && s.age_us > config_.max_sample_age_us) s.status = SchunkStatus::stale;
  return s;
}

void SchunkDriver::request_bias(std::uint16_t samples) {
  bias_sum_ = {};
  bias_remaining_ = samples;
  bias_total_ = samples;
  if (samples == 0) bias_ = {};
}

// ---- running phase ----

void SchunkDriver::handle_running(const CanFrame& f) {
  const std::uint8_t op = opcode_of(f.can_id);
  const bool in_window = ex_.active && f.timestamp_us >= ex_.sent_us && f.timestamp_us <= ex_.deadline_us;
  const bool gauge_frame = !f.is_rtr() && (op == 0x0 || op == 0x1);
  if (!gauge_frame) {
    if (in_window) {
      note_fault(SchunkStatus::unexpected_id);
    } else {
      ++stats_.unexpected_id;
    }
    return;
  }
  if (!in_window) {
    ++stats_.late_frames;
    return;
  }
  if (op == 0x0) {
    const auto a = decode_gauges_first(config_.base_id, f);
    if (!a) {
      note_fault(SchunkStatus::wrong_dlc);
      return;
    }
    if (ex_.have_first) {
      note_fault(SchunkStatus::out_of_order);
      return;
    }
    ex_.have_first = true;
    ex_.first = *a;
    ex_.first_stamp_us = f.timestamp_us;
    return;
  }
  const auto b = decode_gauges_second(config_.base_id, f);
  if (!b) {
    note_fault(SchunkStatus::wrong_dlc);
    return;
  }
  if (!ex_.have_first) {
    note_fault(SchunkStatus::out_of_order);
    return;
  }
  // A complete reply. An anomaly seen earlier in the window did not keep it from completing: it
  // is counted, the sample stands.
  if (ex_.first_fault != SchunkStatus::ok) finish_cycle(ex_.first_fault);
  ex_.active = false;
  publish(combine(ex_.first, *b), ex_.first_stamp_us, poll_now_);
}

void SchunkDriver::note_fault(SchunkStatus s) {
  if (ex_.first_fault == SchunkStatus::ok) ex_.first_fault = s;
}

void SchunkDriver::close_exchange() {
  if (!ex_.active) return;
  ex_.active = false;
  SchunkStatus s = ex_.first_fault;
  if (s == SchunkStatus::ok) s = ex_.have_first ? SchunkStatus::partial_reply : SchunkStatus::reply_timeout;
  finish_cycle(s);
}

void SchunkDriver::finish_cycle(SchunkStatus s) {
  switch (s) {
    case SchunkStatus::reply_timeout: ++stats_.reply_timeouts; break;
    case SchunkStatus::partial_reply: ++stats_.partial_replies; break;
    case SchunkStatus::out_of_order: ++stats_.out_of_order; break;
    case SchunkStatus::wrong_dlc: ++stats_.wrong_dlc; break;
    case SchunkStatus::unexpected_id: ++stats_.unexpected_id; break;
    case SchunkStatus::bus_error: ++stats_.bus_errors; break;
    case SchunkStatus::bus_off: ++stats_.bus_off; break;
    case SchunkStatus::tx_failed: ++stats_.tx_failures; break;
    case SchunkStatus::sensor_error: ++stats_.sensor_errors; break;
    case SchunkStatus::saturated: ++stats_.saturations; break;
    case SchunkStatus::gauge_stuck: ++stats_.stuck_gauges; break;
    default: break;
  }
  sample_.status = s;
}

void SchunkDriver::publish(const GaugeReading& reading, TimeUs stamp_us, TimeUs now) {
  ++stats_.samples;
  Vec6 sg;
  Vec6 tared;
  for (int i = 0; i < 6; ++i) {
    sg(i) = reading.gauges[static_cast<std::size_t>(i)];
    tared(i) = sg(i) - bias_[static_cast<std::size_t>(i)];
  }
  sample_.W_fs_raw = info_.gain * sg;
  sample_.W_fs = info_.gain * tared;
  sample_.gauges = reading;
  sample_.stamp_us = stamp_us;
  ++sample_.sequence;

  std::uint8_t clipped = 0;
  std::uint8_t over = 0;
  bool stuck = false;
  for (int i = 0; i < 6; ++i) {
    const auto idx = static_cast<std::size_t>(i);
    const std::int16_t g = reading.gauges[idx];
    if (g >= config_.gauge_rail_counts || g <= -config_.gauge_rail_counts) clipped |= static_cast<std::uint8_t>(1u << i);
    const double range = i < 3 ? config_.force_range_n : config_.torque_range_nmm;
    if (std::fabs(sample_.W_fs_raw(i)) > range) over |= static_cast<std::uint8_t>(1u << i);
    if (sample_.sequence > 1 && g == last_gauges_[idx]) {
      if (unchanged_[idx] < 0xFFFFu) ++unchanged_[idx];
    } else {
      unchanged_[idx] = 0;
    }
    last_gauges_[idx] = g;
  }
  if (config_.stuck_gauge_cycles != 0) {
    for (std::size_t i = 0; i < 6 && !stuck; ++i) {
      if (unchanged_[i] < config_.stuck_gauge_cycles) continue;
      for (std::size_t j = 0; j < 6; ++j) {
        if (j != i && unchanged_[j] < unchanged_[i]) stuck = true;  // another gauge moved meanwhile
      }
    }
  }
  sample_.clipped_gauges = clipped;
  sample_.saturated_axes = over;

  SchunkStatus s = SchunkStatus::ok;
  if (reading.status != 0u) {
    s = SchunkStatus::sensor_error;
  } else if (clipped != 0u || over != 0u) {
    s = SchunkStatus::saturated;
  } else if (stuck) {
    s = SchunkStatus::gauge_stuck;
  }
  finish_cycle(s);
  if (s == SchunkStatus::ok) {
    ++stats_.good_samples;
    if (bias_remaining_ != 0) {
      for (std::size_t i = 0; i < 6; ++i) bias_sum_[i] += sg(static_cast<int>(i));
      if (--bias_remaining_ == 0) {
        for (std::size_t i = 0; i < 6; ++i) bias_[i] = bias_sum_[i] / bias_total_;
      }
    }
  }
  if ((reading.status & kStatusCanBusError) != 0u && config_.reset_on_can_bus_error) begin_reset(now);
}

void SchunkDriver::begin_reset(TimeUs now) {
  send(request_reset(config_.base_id), now);
  ++stats_.resets;
  ex_ = Exchange{};
  phase_ = Phase::resetting;
  reset_until_us_ = now + config_.reset_recovery_us;
}

// ---- start-up ----

void SchunkDriver::send_startup_request(TimeUs now) {
  const std::uint8_t base = config_.base_id;
  CanFrame f;
  switch (step_) {
    case StartupStep::firmware_version: f = request_read_firmware_version(base); break;
    case StartupStep::serial_number: f = request_read_serial(base); break;
    case StartupStep::set_calibration: f = request_set_active_calibration(base, config_.calibration); break;
    case StartupStep::unit_codes: f = request_read_unit_codes(base); break;
    case StartupStep::counts_per_unit: f = request_read_counts_per_unit(base); break;
    case StartupStep::matrix_rows: f = request_read_matrix_row(base, step_index_); break;
    case StartupStep::adc_voltages: f = request_read_adc_voltage(base, kAdcOrder[step_index_]); break;
    case StartupStep::done: return;
  }
  matrix_parts_ = 0;
  step_pending_ = true;
  step_sent_us_ = now;
  step_deadline_us_ = now + config_.startup_reply_timeout_us;
  if (!send(f, now)) ++stats_.tx_failures;  // the step times out and is retried
}

void SchunkDriver::handle_startup(const CanFrame& f) {
  if (!step_pending_ || f.timestamp_us < step_sent_us_) {
    ++stats_.late_frames;
    return;
  }
  const std::uint8_t base = config_.base_id;
  const std::uint8_t op = opcode_of(f.can_id);
  // A frame the current step does not expect is counted; the step waits for its reply (and is
  // retried on timeout).
  auto reject = [this](DecodeError e) {
    if (e == DecodeError::wrong_dlc) {
      ++stats_.wrong_dlc;
    } else {
      ++stats_.unexpected_id;
    }
  };
  switch (step_) {
    case StartupStep::firmware_version: {
      const auto r = decode_firmware_version(base, f);
      if (!r) return reject(r.error());
      info_.firmware = *r;
      break;
    }
    case StartupStep::serial_number: {
      const auto r = decode_serial(base, f);
      if (!r) return reject(r.error());
      info_.serial = *r;
      break;
    }
    case StartupStep::set_calibration: {
      const auto r = decode_active_calibration(base, f);
      if (!r) return reject(r.error());
      if (*r != config_.calibration) return fail_startup(SchunkStatus::calibration_rejected);
      info_.calibration = *r;
      break;
    }
    case StartupStep::unit_codes: {
      const auto r = decode_unit_codes(base, f);
      if (!r) {
        if (r.error() == DecodeError::bad_value) return fail_startup(SchunkStatus::unsupported_units);
        return reject(r.error());
      }
      info_.units = *r;
      break;
    }
    case StartupStep::counts_per_unit: {
      const auto r = decode_counts_per_unit(base, f);
      if (!r) {
        if (r.error() == DecodeError::bad_value) return fail_startup(SchunkStatus::invalid_calibration);
        return reject(r.error());
      }
      info_.counts = *r;
      break;
    }
    case StartupStep::matrix_rows: {
      if (op < 0x2 || op > 0x4) return reject(DecodeError::wrong_id);
      const auto r = decode_matrix_part(base, f);
      if (!r) return reject(r.error());
      const int part = r->part;
      if ((matrix_parts_ & (1u << part)) != 0u) return reject(DecodeError::wrong_id);  // duplicate
      for (int k = 0; k < 2; ++k) {
        const float v = r->values[k];
        if (!std::isfinite(v)) return fail_startup(SchunkStatus::invalid_calibration);
        info_.matrix(step_index_, 2 * part + k) = static_cast<double>(v);
      }
      matrix_parts_ = static_cast<std::uint8_t>(matrix_parts_ | (1u << part));
      if (matrix_parts_ != 0x7u) return;  // the row is not complete yet
      break;
    }
    case StartupStep::adc_voltages: {
      const auto r = decode_adc_voltage(base, f);
      if (!r) return reject(r.error());
      info_.adc[step_index_] = *r;
      break;
    }
    case StartupStep::done: return;
  }
  startup_reply_done(poll_now_);
}

void SchunkDriver::startup_reply_done(TimeUs now) {
  step_pending_ = false;
  attempts_ = 0;
  switch (step_) {
    case StartupStep::firmware_version: step_ = StartupStep::serial_number; break;
    case StartupStep::serial_number: step_ = StartupStep::set_calibration; break;
    case StartupStep::set_calibration: step_ = StartupStep::unit_codes; break;
    case StartupStep::unit_codes: step_ = StartupStep::counts_per_unit; break;
    case StartupStep::counts_per_unit:
      step_ = StartupStep::matrix_rows;
      step_index_ = 0;
      break;
    case StartupStep::matrix_rows:
      if (++step_index_ < kMatrixRows) break;
      step_index_ = 0;
      step_ = config_.read_adc_at_startup ? StartupStep::adc_voltages : StartupStep::done;
      break;
    case StartupStep::adc_voltages:
      if (++step_index_ < 5) break;
      step_index_ = 0;
      step_ = StartupStep::done;
      break;
    case StartupStep::done: break;
  }
  if (step_ != StartupStep::done) {
    send_startup_request(now);
    return;
  }
  build_gain();
  phase_ = Phase::running;
  sample_.status = SchunkStatus::starting;  // until the first gauge reply
}

void SchunkDriver::fail_startup(SchunkStatus s) {
  phase_ = Phase::failed;
  step_pending_ = false;
  sample_.status = s;
}

void SchunkDriver::build_gain() {
  const double f_unit = newtons_per_force_unit(info_.units.force) / static_cast<double>(info_.counts.force);
  const double t_unit = newton_mm_per_torque_unit(info_.units.torque) / static_cast<double>(info_.counts.torque);
  for (int r = 0; r < 6; ++r) info_.gain.row(r) = info_.matrix.row(r) * (r < 3 ? f_unit : t_unit);
}

bool SchunkDriver::send(const CanFrame& f, TimeUs now) {
  return port_.send(f, now + config_.tx_deadline_us) == HalStatus::ok;
}

}  // namespace visforce::hal::schunk
