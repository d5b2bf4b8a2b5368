#pragma once
// Pure parts of the STM32H743 FDCAN driver (RM0433 chapter "Controller area network with flexible
// data rate (FDCAN)", a Bosch M_CAN): nominal bit timing, the message RAM layout and its register
// encodings, the Rx/Tx element formats, 16-bit time stamp extension and the protocol status
// decoding. No register access here, so the host tests can check all of it.

#include <cstdint>

#include "core/types.hpp"
#include "visforce/hal/can_frame.hpp"
#include "visforce/hal/can_port.hpp"

namespace visforce::board::stm32h743::fdcan {

// ---- nominal bit timing (NBTP) ----

struct BitTiming {
  std::uint32_t prescaler = 0;  ///< NBRP + 1: time quanta = prescaler / kernel clock
  std::uint32_t tseg1 = 0;      ///< NTSEG1 + 1: propagation + phase 1 segments (tq)
  std::uint32_t tseg2 = 0;      ///< NTSEG2 + 1: phase 2 segment (tq)
  std::uint32_t sjw = 0;        ///< NSJW + 1: resynchronisation jump width (tq)
  std::uint32_t bitrate = 0;    ///< achieved bit rate
  std::uint32_t sample_point_permille = 0;
  constexpr std::uint32_t quanta() const { return 1 + tseg1 + tseg2; }
  bool ok() const { return prescaler != 0; }
};

/// The sample point the CiA and Linux's can_calc_bittiming aim at: 87.5 % up to 500 kbit/s,
/// 80 % up to 800 kbit/s, 75 % above.
constexpr std::uint32_t default_sample_point_permille(std::uint32_t bitrate) {
  return bitrate > 800'000u ? 750u : bitrate > 500'000u ? 800u : 875u;
}

/// Exact-rate timing closest to the sample point (ties: the smaller prescaler, i.e. more quanta).
/// M_CAN limits: prescaler 1..512, tseg1 2..256, tseg2 2..128, sjw ≤ tseg2. SJW = tseg2.
/// Returns a timing with prescaler 0 when no exact one exists.
BitTiming compute_bit_timing(std::uint32_t kernel_hz, std::uint32_t bitrate, std::uint32_t sample_point_permille);

/// The NBTP register value for a timing.
constexpr std::uint32_t nbtp_value(const BitTiming& t) {
  return ((t.sjw - 1u) << 25) | ((t.prescaler - 1u) << 16) | ((t.tseg1 - 1u) << 8) | (t.tseg2 - 1u);
}

// ---- message RAM ----

constexpr std::uintptr_t kMessageRamBase = 0x4000AC00;  ///< SRAMCAN, shared by FDCAN1 and FDCAN2
constexpr std::uint32_t kMessageRamWords = 2560;        ///< 10 KiB
constexpr std::uint32_t kElementWords = 4;              ///< Rx/Tx element with 8 data bytes
constexpr std::uint32_t kMaxStdFilters = 128;
constexpr std::uint32_t kMaxExtFilters = 64;
constexpr std::uint32_t kMaxRxFifo = 64;
constexpr std::uint32_t kMaxTxBuffers = 32;

struct Layout {
  std::uint32_t std_filter_word = 0, std_filters = 0;
  std::uint32_t ext_filter_word = 0, ext_filters = 0;
  std::uint32_t rx_fifo0_word = 0, rx_fifo0_elements = 0;
  std::uint32_t tx_buffer_word = 0, tx_buffers = 0;
  std::uint32_t end_word = 0;  ///< first word after this controller's section
  bool ok = false;

  /// Register values (word offsets in bits 15:2, counts in 23:16 or 22:16).
  constexpr std::uint32_t sidfc() const { return (std_filters << 16) | (std_filter_word << 2); }
  constexpr std::uint32_t xidfc() const { return (ext_filters << 16) | (ext_filter_word << 2); }
  constexpr std::uint32_t rxf0c() const { return (rx_fifo0_elements << 16) | (rx_fifo0_word << 2); }
  /// Dedicated Tx buffers only (TFQS = 0), so each can be cancelled on its own.
  constexpr std::uint32_t txbc() const { return (tx_buffers << 16) | (tx_buffer_word << 2); }
  constexpr std::uintptr_t rx_element_address(std::uint32_t index) const {
    return kMessageRamBase + 4u * (rx_fifo0_word + index * kElementWords);
  }
  constexpr std::uintptr_t tx_element_address(std::uint32_t index) const {
    return kMessageRamBase + 4u * (tx_buffer_word + index * kElementWords);
  }
  constexpr std::uintptr_t std_filter_address(std::uint32_t index) const {
    return kMessageRamBase + 4u * (std_filter_word + index);
  }
  constexpr std::uintptr_t ext_filter_address(std::uint32_t index) const {
    return kMessageRamBase + 4u * (ext_filter_word + 2u * index);
  }
};

/// Sections laid out one after another from `first_word`: standard filters (1 word each),
/// extended filters (2 words), Rx FIFO 0, Tx buffers (4 words each with 8-byte data).
Layout make_layout(std::uint32_t first_word, std::uint32_t std_filters, std::uint32_t ext_filters,
                   std::uint32_t rx_fifo0_elements, std::uint32_t tx_buffers);

// ---- filters (classic id/mask, matches stored in Rx FIFO 0) ----

/// Standard filter element: SFT = 10 (classic), SFEC = 001 (store in FIFO 0), id, mask.
constexpr std::uint32_t std_filter_element(std::uint32_t id, std::uint32_t mask) {
  return (0b10u << 30) | (0b001u << 27) | ((id & 0x7FFu) << 16) | (mask & 0x7FFu);
}
/// Extended filter element, word 0 (EFEC = 001, EFID1) and word 1 (EFT = 10 classic, EFID2).
constexpr std::uint32_t ext_filter_f0(std::uint32_t id) { return (0b001u << 29) | (id & 0x1FFFFFFFu); }
constexpr std::uint32_t ext_filter_f1(std::uint32_t mask) { return (0b10u << 30) | (mask & 0x1FFFFFFFu); }

/// GFC: with filters, frames matching none are rejected; without, all go to FIFO 0. Remote
/// frames are rejected unless `accept_remote`.
constexpr std::uint32_t gfc_value(bool have_std_filters, bool have_ext_filters, bool accept_remote) {
  const std::uint32_t anfs = have_std_filters ? 0b10u : 0b00u;
  const std::uint32_t anfe = have_ext_filters || have_std_filters ? 0b10u : 0b00u;
  const std::uint32_t rr = accept_remote ? 0u : 0b11u;
  return (anfs << 4) | (anfe << 2) | rr;
}

// ---- elements ----

/// Rx element (4 words) → frame. DLC 9..15 (CAN FD lengths) read as 8 bytes.
hal::CanFrame decode_rx_element(const std::uint32_t words[4]);
/// Rx time stamp (R1 bits 15:0) of an element.
constexpr std::uint16_t rx_timestamp(const std::uint32_t words[4]) { return static_cast<std::uint16_t>(words[1] & 0xFFFFu); }
/// Frame → Tx element (4 words): classic CAN, no event FIFO, message marker `marker`.
void encode_tx_element(const hal::CanFrame& f, std::uint8_t marker, std::uint32_t words[4]);

// ---- time stamps ----

/// The HAL time of a frame stamped `rx_ticks` by the 16-bit counter that read `now_ticks` at
/// `now_us` (one tick = `ns_per_tick`; frames older than one wrap are not representable).
constexpr TimeUs extend_timestamp(TimeUs now_us, std::uint16_t now_ticks, std::uint16_t rx_ticks, std::int64_t ns_per_tick) {
  const auto age_ticks = static_cast<std::uint16_t>(now_ticks - rx_ticks);
  return now_us - (static_cast<TimeUs>(age_ticks) * ns_per_tick) / 1000;
}

// ---- protocol status (PSR) and error counters (ECR) ----

struct ProtocolStatus {
  hal::CanBusState state = hal::CanBusState::error_active;
  std::uint8_t tec = 0;
  std::uint8_t rec = 0;
  std::uint8_t last_error_code = 0;  ///< LEC: 0 none, 1 stuff, 2 form, 3 ack, 4 bit1, 5 bit0, 6 crc, 7 no change
};

constexpr ProtocolStatus decode_status(std::uint32_t psr, std::uint32_t ecr) {
  ProtocolStatus s;
  s.tec = static_cast<std::uint8_t>(ecr & 0xFFu);
  s.rec = static_cast<std::uint8_t>((ecr >> 8) & 0x7Fu);
  s.last_error_code = static_cast<std::uint8_t>(psr & 0x7u);
  if ((psr & (1u << 7)) != 0u) {
    s.state = hal::CanBusState::bus_off;
  } else if ((psr & (1u << 5)) != 0u || (ecr & (1u << 15)) != 0u) {
    s.state = hal::CanBusState::error_passive;
  } else if ((psr & (1u << 6)) != 0u) {
    s.state = hal::CanBusState::error_warning;
  }
  return s;
}

}  // namespace visforce::board::stm32h743::fdcan
