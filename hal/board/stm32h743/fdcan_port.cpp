#include "board/stm32h743/fdcan_port.hpp"

#include "board/stm32h743/gpio.hpp"
#include "registers.hpp"

namespace visforce::board::stm32h743 {
namespace {

using cm7::reg;

constexpr std::uintptr_t kFdcan1 = 0x4000A000;
constexpr std::uintptr_t kCccr = kFdcan1 + 0x018;
constexpr std::uintptr_t kNbtp = kFdcan1 + 0x01C;
constexpr std::uintptr_t kTscc = kFdcan1 + 0x020;
constexpr std::uintptr_t kTscv = kFdcan1 + 0x024;
constexpr std::uintptr_t kEcr = kFdcan1 + 0x040;
constexpr std::uintptr_t kPsr = kFdcan1 + 0x044;
constexpr std::uintptr_t kIr = kFdcan1 + 0x050;
constexpr std::uintptr_t kGfc = kFdcan1 + 0x080;
constexpr std::uintptr_t kSidfc = kFdcan1 + 0x084;
constexpr std::uintptr_t kXidfc = kFdcan1 + 0x088;
constexpr std::uintptr_t kXidam = kFdcan1 + 0x090;
constexpr std::uintptr_t kRxf0c = kFdcan1 + 0x0A0;
constexpr std::uintptr_t kRxf0s = kFdcan1 + 0x0A4;
constexpr std::uintptr_t kRxf0a = kFdcan1 + 0x0A8;
constexpr std::uintptr_t kRxesc = kFdcan1 + 0x0BC;
constexpr std::uintptr_t kTxbc = kFdcan1 + 0x0C0;
constexpr std::uintptr_t kTxesc = kFdcan1 + 0x0C8;
constexpr std::uintptr_t kTxbrp = kFdcan1 + 0x0CC;
constexpr std::uintptr_t kTxbar = kFdcan1 + 0x0D0;
constexpr std::uintptr_t kTxbcr = kFdcan1 + 0x0D4;
constexpr std::uintptr_t kTxbto = kFdcan1 + 0x0D8;
constexpr std::uintptr_t kTxbcf = kFdcan1 + 0x0DC;

constexpr std::uint32_t kCccrInit = 1u << 0;
constexpr std::uint32_t kCccrCce = 1u << 1;
constexpr std::uint32_t kIrRf0l = 1u << 3;  // Rx FIFO 0 message lost

constexpr Pin kTx{kGpioH, 13};
constexpr Pin kRx{kGpioH, 14};
constexpr std::uint32_t kAfFdcan = 9;

// A bounded wait for a handshake bit (the controller answers within a few bit times).
template <class Pred>
bool wait_for(Pred done) {
  for (std::uint32_t i = 0; i < 1'000'000u; ++i) {
    if (done()) return true;
  }
  return false;
}

}  // namespace

bool FdcanPort::enter_init() {
  reg(kCccr) |= kCccrInit;
  if (!wait_for([] { return (reg(kCccr) & kCccrInit) != 0u; })) return false;
  reg(kCccr) |= kCccrCce;
  return true;
}

bool FdcanPort::leave_init() {
  reg(kCccr) &= ~kCccrInit;  // CCE clears with INIT
  return wait_for([] { return (reg(kCccr) & kCccrInit) == 0u; });
}

hal::HalStatus FdcanPort::init(const FdcanConfig& config) {
  config_ = config;
  const fdcan::BitTiming t =
      fdcan::compute_bit_timing(config.kernel_hz, config.bitrate, fdcan::default_sample_point_permille(config.bitrate));
  layout_ = fdcan::make_layout(0, kStdFilterSlots, kExtFilterSlots, kRxFifo, kTxBuffers);
  if (!t.ok() || !layout_.ok) return hal::HalStatus::invalid_argument;
  ns_per_tick_ = static_cast<std::int64_t>(1'000'000'000ull / config.bitrate);

  // Kernel clock: HSE (FDCANSEL = 00 after reset).
  reg(kRccCr) |= 1u << 16;
  if (!wait_for([] { return (reg(kRccCr) & (1u << 17)) != 0u; })) return hal::HalStatus::not_ready;
  reg(kRccD2Ccip1r) &= ~(3u << 28);
  reg(kRccApb1HEnr) |= 1u << 8;
  cm7::dsb();
  configure_af(kTx, kAfFdcan);
  configure_af(kRx, kAfFdcan);

  if (!enter_init()) return hal::HalStatus::not_ready;
  reg(kCccr) &= ~((1u << 8) | (1u << 9) | (1u << 6) | (1u << 5) | (1u << 7));  // classic CAN, auto retransmit, no test/monitor
  reg(kNbtp) = fdcan::nbtp_value(t);
  reg(kTscc) = 0b01u;  // time stamp counter, one tick per bit time
  for (std::uint32_t w = layout_.std_filter_word; w < layout_.end_word; ++w) reg(fdcan::kMessageRamBase + 4u * w) = 0u;
  reg(kSidfc) = (0u << 16) | (layout_.std_filter_word << 2);  // no filter in use yet: accept all
  reg(kXidfc) = (0u << 16) | (layout_.ext_filter_word << 2);
  reg(kXidam) = 0x1FFFFFFFu;
  reg(kGfc) = fdcan::gfc_value(false, false, true);
  reg(kRxf0c) = layout_.rxf0c();  // blocking mode: a full FIFO drops new frames (RF0L)
  reg(kRxesc) = 0u;               // 8-byte data fields
  reg(kTxbc) = layout_.txbc();
  reg(kTxesc) = 0u;
  reg(kIr) = 0xFFFFFFFFu;
  if (!leave_init()) return hal::HalStatus::not_ready;
  started_ = true;
  pending_ = cancelling_ = 0;
  return hal::HalStatus::ok;
}

hal::HalStatus FdcanPort::set_filters(const hal::CanFilter* filters, std::size_t count) {
  if (!started_) return hal::HalStatus::not_ready;
  std::uint32_t n_std = 0;
  std::uint32_t n_ext = 0;
  for (std::size_t i = 0; i < count; ++i) {
    ((filters[i].id & hal::kCanEffFlag) != 0u ? n_ext : n_std) += 1;
  }
  if (n_std > kStdFilterSlots || n_ext > kExtFilterSlots) return hal::HalStatus::invalid_argument;
  if (!enter_init()) return hal::HalStatus::io_error;
  std::uint32_t s = 0;
  std::uint32_t e = 0;
  bool remote = false;
  for (std::size_t i = 0; i < count; ++i) {
    const hal::CanFilter& f = filters[i];
    remote = remote || (f.mask & hal::kCanRtrFlag) == 0u;  // a filter that does not exclude RTR
    if ((f.id & hal::kCanEffFlag) != 0u) {
      reg(layout_.ext_filter_address(e)) = fdcan::ext_filter_f0(f.id);
      reg(layout_.ext_filter_address(e) + 4u) = fdcan::ext_filter_f1(f.mask);
      ++e;
    } else {
      reg(layout_.std_filter_address(s)) = fdcan::std_filter_element(f.id, f.mask);
      ++s;
    }
  }
  reg(kSidfc) = (n_std << 16) | (layout_.std_filter_word << 2);
  reg(kXidfc) = (n_ext << 16) | (layout_.ext_filter_word << 2);
  reg(kGfc) = count == 0 ? fdcan::gfc_value(false, false, true) : fdcan::gfc_value(n_std != 0u, true, remote);
  return leave_init() ? hal::HalStatus::ok : hal::HalStatus::io_error;
}

void FdcanPort::push_error(const hal::CanFrame& e) {
  if (error_count_ == 8u) {
    ++stats_.rx_overruns;
    return;
  }
  errors_[(error_head_ + error_count_) % 8u] = e;
  ++error_count_;
}

void FdcanPort::service(TimeUs now) {
  // Tx buffers: transmitted, cancelled, or past their deadline.
  const std::uint32_t done = reg(kTxbto);
  const std::uint32_t cancelled = reg(kTxbcf);
  for (std::uint32_t i = 0; i < kTxBuffers; ++i) {
    const std::uint32_t bit = 1u << i;
    if ((pending_ & bit) == 0u) continue;
    if ((reg(kTxbrp) & bit) == 0u) {
      if ((done & bit) != 0u) {
        ++stats_.tx_frames;
      } else if ((cancelled & bit) != 0u) {
        ++stats_.tx_deadline_missed;
      }
      pending_ &= ~bit;
      cancelling_ &= ~bit;
    } else if (now > deadline_[i] && (cancelling_ & bit) == 0u) {
      reg(kTxbcr) = bit;
      cancelling_ |= bit;
    }
  }
  // Lost frames.
  if ((reg(kIr) & kIrRf0l) != 0u) {
    reg(kIr) = kIrRf0l;
    ++stats_.rx_overruns;
  }
  // Protocol state and errors, reported as error frames.
  const fdcan::ProtocolStatus s = fdcan::decode_status(reg(kPsr), reg(kEcr));
  stats_.tx_error_counter = s.tec;
  stats_.rx_error_counter = s.rec;
  hal::CanFrame e;
  e.len = 8;
  e.timestamp_us = now;
  e.data[6] = s.tec;
  e.data[7] = s.rec;
  if (s.last_error_code != 0u && s.last_error_code != 7u) {
    ++stats_.bus_errors;
    e.can_id = hal::kCanErrFlag | hal::kCanErrCnt | (s.last_error_code == 3u ? hal::kCanErrAck : hal::kCanErrProt);
    e.data[3] = s.last_error_code == 6u ? hal::kCanErrProtLocCrcSeq : 0u;
    push_error(e);
  }
  if (s.state != status_.state) {
    e.data[3] = 0;
    if (s.state == hal::CanBusState::bus_off) {
      e.can_id = hal::kCanErrFlag | hal::kCanErrCnt | hal::kCanErrBusOff;
      ++stats_.bus_off_events;
      bus_off_since_ = now;
    } else if (status_.state == hal::CanBusState::bus_off) {
      e.can_id = hal::kCanErrFlag | hal::kCanErrCnt | hal::kCanErrRestarted;
    } else {
      e.can_id = hal::kCanErrFlag | hal::kCanErrCnt | hal::kCanErrCrtl;
      e.data[1] = s.state == hal::CanBusState::error_passive   ? hal::kCanErrCrtlTxPassive
                  : s.state == hal::CanBusState::error_warning ? hal::kCanErrCrtlTxWarning
                                                               : hal::kCanErrCrtlActive;
    }
    push_error(e);
  }
  status_ = s;
  // Bus-off recovery: the controller waits in INIT until software lets it go.
  if (s.state == hal::CanBusState::bus_off && (reg(kCccr) & kCccrInit) != 0u &&
      now - bus_off_since_ >= config_.bus_off_hold_us) {
    reg(kCccr) &= ~kCccrInit;
  }
}

hal::HalStatus FdcanPort::send(const hal::CanFrame& frame, TimeUs deadline_us) {
  if (!started_) return hal::HalStatus::not_ready;
  if (!hal::is_valid_frame(frame) || frame.is_error()) return hal::HalStatus::invalid_argument;
  const TimeUs now = clock_.now_us();
  service(now);
  if (status_.state == hal::CanBusState::bus_off) return hal::HalStatus::bus_off;
  if (now > deadline_us) {
    ++stats_.tx_deadline_missed;
    return hal::HalStatus::deadline_missed;
  }
  const std::uint32_t busy = pending_ | reg(kTxbrp);
  for (std::uint32_t i = 0; i < kTxBuffers; ++i) {
    if ((busy & (1u << i)) != 0u) continue;
    std::uint32_t words[4];
    fdcan::encode_tx_element(frame, static_cast<std::uint8_t>(i), words);
    const std::uintptr_t a = layout_.tx_element_address(i);
    for (std::uint32_t w = 0; w < 4u; ++w) reg(a + 4u * w) = words[w];
    cm7::dsb();
    deadline_[i] = deadline_us;
    pending_ |= 1u << i;
    reg(kTxbar) = 1u << i;
    return hal::HalStatus::ok;
  }
  ++stats_.tx_deadline_missed;  // all buffers busy: it could not be queued
  return hal::HalStatus::deadline_missed;
}

hal::HalStatus FdcanPort::receive(hal::CanFrame& out) {
  if (!started_) return hal::HalStatus::not_ready;
  const TimeUs now = clock_.now_us();
  service(now);
  if (error_count_ != 0u) {
    out = errors_[error_head_];
    error_head_ = (error_head_ + 1u) % 8u;
    --error_count_;
    ++stats_.error_frames;
    return hal::HalStatus::ok;
  }
  const std::uint32_t s = reg(kRxf0s);
  if ((s & 0x7Fu) == 0u) return hal::HalStatus::empty;
  const std::uint32_t index = (s >> 8) & 0x3Fu;
  const std::uintptr_t a = layout_.rx_element_address(index);
  std::uint32_t words[4];
  for (std::uint32_t w = 0; w < 4u; ++w) words[w] = reg(a + 4u * w);
  reg(kRxf0a) = index;
  out = fdcan::decode_rx_element(words);
  const auto tscv = static_cast<std::uint16_t>(reg(kTscv) & 0xFFFFu);
  out.timestamp_us = fdcan::extend_timestamp(now, tscv, fdcan::rx_timestamp(words), ns_per_tick_);
  ++stats_.rx_frames;
  return hal::HalStatus::ok;
}

}  // namespace visforce::board::stm32h743
