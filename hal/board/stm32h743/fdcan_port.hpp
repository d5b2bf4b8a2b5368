#pragma once
// FDCAN1 of the STM32H743 as a hal::CanPort, in classic CAN mode (RM0433 "FDCAN"; the register and
// message RAM choices are listed in docs/porting.md). Polled: the control step calls receive()
// each cycle, so no interrupt is needed and timing stays deterministic.
//
//  - kernel clock HSE (FDCANSEL = 00, 25 MHz on the STM32H743I-EVAL), pins PH13 TX / PH14 RX (AF9)
//  - message RAM words 0..: 8 standard filters, 4 extended filters, Rx FIFO 0 with 32 elements,
//    8 dedicated Tx buffers (4 words per element, 8 data bytes); FDCAN2 may use the rest
//  - time stamps: the 16-bit counter at one tick per bit time (TSCC.TSS = 01), extended to HAL
//    microseconds when a frame is read
//  - a Tx buffer still pending at its deadline is cancelled (TXBCR) and counted
//  - bus-off: the controller sets CCCR.INIT; after bus_off_hold_us the driver clears INIT and the
//    controller rejoins after 129 × 11 recessive bits
//  - bus errors and state changes are reported as Linux-style error frames through receive()

#include <cstdint>

#include "board/stm32h743/fdcan_layout.hpp"
#include "visforce/hal/can_port.hpp"
#include "visforce/hal/clock.hpp"

namespace visforce::board::stm32h743 {

struct FdcanConfig {
  std::uint32_t kernel_hz = 25'000'000;
  std::uint32_t bitrate = 1'000'000;
  TimeUs bus_off_hold_us = 100'000;
};

class FdcanPort final : public hal::CanPort {
 public:
  static constexpr std::uint32_t kStdFilterSlots = 8;
  static constexpr std::uint32_t kExtFilterSlots = 4;
  static constexpr std::uint32_t kRxFifo = 32;
  static constexpr std::uint32_t kTxBuffers = 8;

  explicit FdcanPort(const hal::Clock& clock) : clock_(clock) {}

  /// Clocks, pins, controller and message RAM; not_ready when the bit rate cannot be made
  /// exactly from the kernel clock or the controller does not leave initialisation.
  hal::HalStatus init(const FdcanConfig& config);

  hal::HalStatus send(const hal::CanFrame& frame, TimeUs deadline_us) override;
  hal::HalStatus receive(hal::CanFrame& out) override;
  hal::HalStatus set_filters(const hal::CanFilter* filters, std::size_t count) override;
  hal::CanBusState state() const override { return started_ ? status_.state : hal::CanBusState::stopped; }
  hal::CanStats stats() const override { return stats_; }

 private:
  void service(TimeUs now);
  void push_error(const hal::CanFrame& e);
  bool enter_init();
  bool leave_init();

  const hal::Clock& clock_;
  FdcanConfig config_{};
  fdcan::Layout layout_{};
  fdcan::ProtocolStatus status_{};
  std::int64_t ns_per_tick_ = 1000;
  bool started_ = false;
  TimeUs deadline_[kTxBuffers] = {};
  std::uint32_t pending_ = 0;     // Tx buffers we have requested
  std::uint32_t cancelling_ = 0;  // ... of which a cancellation was requested
  TimeUs bus_off_since_ = 0;
  hal::CanStats stats_{};
  hal::CanFrame errors_[8] = {};
  std::uint32_t error_head_ = 0;
  std::uint32_t error_count_ = 0;
};

}  // namespace visforce::board::stm32h743
