#include "board/stm32h743/fdcan_layout.hpp"

namespace visforce::board::stm32h743::fdcan {

BitTiming compute_bit_timing(std::uint32_t kernel_hz, std::uint32_t bitrate, std::uint32_t sample_point_permille) {
  BitTiming best;
  std::uint32_t best_error = 0xFFFFFFFFu;
  if (bitrate == 0u || kernel_hz == 0u) return best;
  for (std::uint32_t brp = 1; brp <= 512u; ++brp) {
    const std::uint64_t per_bit = static_cast<std::uint64_t>(brp) * bitrate;
    if (kernel_hz % per_bit != 0u) continue;
    const auto quanta = static_cast<std::uint32_t>(kernel_hz / per_bit);
    if (quanta < 5u || quanta > 1u + 256u + 128u) continue;
    // Sync segment + tseg1 ends at the sample point: round((quanta * sp) / 1000) quanta.
    std::uint32_t before = (quanta * sample_point_permille + 500u) / 1000u;
    if (before < 3u) before = 3u;
    std::uint32_t tseg1 = before - 1u;
    std::uint32_t tseg2 = quanta - 1u - tseg1;
    if (tseg2 < 2u) {
      tseg2 = 2u;
      tseg1 = quanta - 1u - tseg2;
    }
    if (tseg2 > 128u) {
      tseg2 = 128u;
      tseg1 = quanta - 1u - tseg2;
    }
    if (tseg1 < 2u || tseg1 > 256u) continue;
    const std::uint32_t sp = (1u + tseg1) * 1000u / quanta;
    const std::uint32_t error = sp > sample_point_permille ? sp - sample_point_permille : sample_point_permille - sp;
    if (error < best_error) {
      best_error = error;
      best.prescaler = brp;
      best.tseg1 = tseg1;
      best.tseg2 = tseg2;
      best.sjw = tseg2;
      best.bitrate = bitrate;
      best.sample_point_permille = sp;
    }
  }
  return best;
}

Layout make_layout(std::uint32_t first_word, std::uint32_t std_filters, std::uint32_t ext_filters,
                   std::uint32_t rx_fifo0_elements, std::uint32_t tx_buffers) {
  Layout l;
  if (std_filters > kMaxStdFilters || ext_filters > kMaxExtFilters || rx_fifo0_elements == 0u ||
      rx_fifo0_elements > kMaxRxFifo || tx_buffers == 0u || tx_buffers > kMaxTxBuffers) {
    return l;
  }
  std::uint32_t w = first_word;
  l.std_filter_word = w;
  l.std_filters = std_filters;
  w += std_filters;
  l.ext_filter_word = w;
  l.ext_filters = ext_filters;
  w += 2u * ext_filters;
  l.rx_fifo0_word = w;
  l.rx_fifo0_elements = rx_fifo0_elements;
  w += kElementWords * rx_fifo0_elements;
  l.tx_buffer_word = w;
  l.tx_buffers = tx_buffers;
  w += kElementWords * tx_buffers;
  l.end_word = w;
  l.ok = w <= kMessageRamWords && w < (1u << 14);  // addresses are 14-bit word offsets
  return l;
}

hal::CanFrame decode_rx_element(const std::uint32_t words[4]) {
  hal::CanFrame f;
  const std::uint32_t r0 = words[0];
  const std::uint32_t r1 = words[1];
  const bool xtd = (r0 & (1u << 30)) != 0u;
  const bool rtr = (r0 & (1u << 29)) != 0u;
  f.can_id = xtd ? ((r0 & 0x1FFFFFFFu) | hal::kCanEffFlag) : ((r0 >> 18) & 0x7FFu);
  if (rtr) f.can_id |= hal::kCanRtrFlag;
  const std::uint32_t dlc = (r1 >> 16) & 0xFu;
  f.len = static_cast<std::uint8_t>(dlc > 8u ? 8u : dlc);
  for (std::uint32_t i = 0; i < 8u; ++i) f.data[i] = static_cast<std::uint8_t>(words[2 + i / 4] >> (8u * (i % 4u)));
  return f;
}

void encode_tx_element(const hal::CanFrame& f, std::uint8_t marker, std::uint32_t words[4]) {
  std::uint32_t t0 = 0;
  if (f.is_extended()) {
    t0 = (1u << 30) | (f.can_id & 0x1FFFFFFFu);
  } else {
    t0 = (f.can_id & 0x7FFu) << 18;
  }
  if (f.is_rtr()) t0 |= 1u << 29;
  const std::uint32_t len = f.len > 8u ? 8u : f.len;
  words[0] = t0;
  words[1] = (static_cast<std::uint32_t>(marker) << 24) | (len << 16);  // EFC = 0, FDF = 0, BRS = 0
  words[2] = 0;
  words[3] = 0;
  for (std::uint32_t i = 0; i < len; ++i) words[2 + i / 4] |= static_cast<std::uint32_t>(f.data[i]) << (8u * (i % 4u));
}

}  // namespace visforce::board::stm32h743::fdcan
