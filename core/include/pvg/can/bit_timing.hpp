// How long a frame occupies the bus, worst case, from ISO 11898-1 frame layouts.
//
// Classic, 11-bit id: SOF 1, id 11, RTR 1, IDE 1, r0 1, DLC 4, data 8n, CRC 15 are
// stuffed (34 + 8n bits); CRC delimiter 1, ACK 2, EOF 7 and the 3-bit intermission are
// not: 47 + 8n bits plus at most ⌊(34 + 8n − 1)/4⌋ stuff bits (a stuff bit after the
// first 5 equal bits, then every 4). 8 bytes: 111 + 24 = 135 bits.
// Classic, 29-bit id: SRR 1, IDE 1, 18 more id bits and r1 add 20 stuffed bits.
//
// CAN FD, 11-bit id: arbitration phase (nominal rate) SOF 1, id 11, RRS 1, IDE 1, FDF 1,
// res 1, BRS 1 = 17 bits; data phase (data rate when BRS is set) ESI 1, DLC 4, data 8n,
// then the stuff count 4, CRC 17 (n ≤ 16) or 21, one fixed stuff bit before the stuff
// count and one after every 4 bits of stuff count + CRC (6 or 7), CRC delimiter 1;
// back at nominal rate: ACK 2, EOF 7, intermission 3. Dynamic stuffing covers SOF..data
// (22 + 8n bits): ⌊(21 + 8n)/4⌋ stuff bits, of which we count the ⌊16/4⌋ = 4 that can
// fall in the 17 arbitration bits at the (slower) nominal rate — an upper bound.
// Without BRS every bit is at the nominal rate.
#pragma once

#include <cstdint>

#include "pvg/hal/can.hpp"

namespace pvg::can {

struct BitRates {
  std::uint32_t nominal_bps = 1'000'000;  // arbitration phase and classic frames [bit/s]
  std::uint32_t data_bps = 5'000'000;     // FD data phase with BRS [bit/s]
};

struct FrameBits {
  std::uint32_t nominal = 0;  // bits at the nominal rate (incl. stuffing and intermission)
  std::uint32_t data = 0;     // bits at the data rate (FD with BRS only)
};

constexpr std::uint32_t worst_case_stuff_bits(std::uint32_t stuffed_region_bits) noexcept {
  return stuffed_region_bits == 0 ? 0 : (stuffed_region_bits - 1) / 4;
}

constexpr FrameBits worst_case_frame_bits(bool fd, bool brs, bool extended, std::uint8_t length) noexcept {
  const std::uint32_t payload = 8u * length;
  FrameBits b;
  if (!fd) {
    const std::uint32_t stuffed = (extended ? 54u : 34u) + payload;
    b.nominal = stuffed + worst_case_stuff_bits(stuffed) + 13u;  // CRC del, ACK 2, EOF 7, IFS 3
    return b;
  }
  const std::uint32_t arbitration = extended ? 36u : 17u;
  const std::uint32_t dynamic_region = arbitration + 5u + payload;
  const std::uint32_t stuff_total = worst_case_stuff_bits(dynamic_region);
  const std::uint32_t stuff_arbitration = worst_case_stuff_bits(arbitration);
  const bool crc21 = length > 16;
  const std::uint32_t crc_field = 4u + (crc21 ? 21u : 17u) + (crc21 ? 7u : 6u);  // SC, CRC, fixed stuff
  const std::uint32_t data_phase = 5u + payload + (stuff_total - stuff_arbitration) + crc_field + 1u;
  const std::uint32_t nominal_phase = arbitration + stuff_arbitration + 12u;  // ACK 2, EOF 7, IFS 3
  if (brs) {
    b.nominal = nominal_phase;
    b.data = data_phase;
  } else {
    b.nominal = nominal_phase + data_phase;
  }
  return b;
}

constexpr FrameBits worst_case_frame_bits(const hal::CanFrame& f) noexcept {
  return worst_case_frame_bits(f.fd, f.fd && f.bit_rate_switch, f.extended, f.length);
}

// Duration in nanoseconds, rounded up.
constexpr std::uint64_t duration_ns(const FrameBits& bits, const BitRates& rates) noexcept {
  const auto ceil_div = [](std::uint64_t a, std::uint64_t b) { return (a + b - 1) / b; };
  return ceil_div(std::uint64_t{bits.nominal} * 1'000'000'000ull, rates.nominal_bps) +
         (bits.data == 0 ? 0 : ceil_div(std::uint64_t{bits.data} * 1'000'000'000ull, rates.data_bps));
}

constexpr std::uint64_t worst_case_duration_ns(const hal::CanFrame& f, const BitRates& rates) noexcept {
  return duration_ns(worst_case_frame_bits(f), rates);
}

}  // namespace pvg::can
