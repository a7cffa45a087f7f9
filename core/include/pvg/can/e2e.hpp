// Frame-level protection of pvg's own frames (cyclic PDOs and the host link), in the
// style of AUTOSAR E2E profiles 1/2: byte 0 is a CRC-8 (SAE J1850: polynomial 0x1D,
// init 0xFF, final XOR 0xFF), byte 1 an alive counter. The CRC covers a data ID made of
// the 11-bit identifier and the payload length, then bytes 1..length-1, so a frame
// that arrives under another identifier (addressing, masquerade) or with another length
// fails the check even when its bytes are intact. The bus's own CRC protects bits on
// the wire; this catches what happens above it (gateways, memory, wrong senders).
// See docs/can-protocol.md for what the receiver does with the counter.
#pragma once

#include <cstdint>

#include "pvg/hal/can.hpp"

namespace pvg::can {

inline constexpr std::uint8_t kE2eHeaderBytes = 2;  // [crc][counter]

constexpr std::uint8_t crc8_j1850_update(std::uint8_t crc, std::uint8_t byte) noexcept {
  crc = static_cast<std::uint8_t>(crc ^ byte);
  for (int i = 0; i < 8; ++i) {
    const unsigned shifted = static_cast<unsigned>(crc) << 1u;  // unsigned: no sign change on promotion
    crc = static_cast<std::uint8_t>((crc & 0x80u) ? (shifted ^ 0x1Du) : shifted);
  }
  return crc;
}

// CRC-8 SAE J1850 of a byte string (check value of "123456789": 0x4B).
constexpr std::uint8_t crc8_j1850(const std::uint8_t* bytes, std::size_t n) noexcept {
  std::uint8_t crc = 0xFF;
  for (std::size_t i = 0; i < n; ++i) crc = crc8_j1850_update(crc, bytes[i]);
  return static_cast<std::uint8_t>(crc ^ 0xFFu);
}

// The E2E CRC of a frame: data ID (id low, id high, length), then bytes 1..length-1.
constexpr std::uint8_t e2e_crc(const hal::CanFrame& f) noexcept {
  std::uint8_t crc = 0xFF;
  crc = crc8_j1850_update(crc, static_cast<std::uint8_t>(f.id & 0xFFu));
  crc = crc8_j1850_update(crc, static_cast<std::uint8_t>((f.id >> 8) & 0x07u));
  crc = crc8_j1850_update(crc, f.length);
  for (std::size_t i = 1; i < f.length; ++i) crc = crc8_j1850_update(crc, f.data[i]);
  return static_cast<std::uint8_t>(crc ^ 0xFFu);
}

// Writes the counter into byte 1 and then the CRC into byte 0 (length ≥ 2).
constexpr void e2e_protect(hal::CanFrame& f, std::uint8_t counter) noexcept {
  f.data[1] = counter;
  f.data[0] = e2e_crc(f);
}

// True when the frame is long enough to carry the header and its CRC matches.
constexpr bool e2e_crc_ok(const hal::CanFrame& f) noexcept {
  return f.length >= kE2eHeaderBytes && f.data[0] == e2e_crc(f);
}

constexpr std::uint8_t e2e_counter(const hal::CanFrame& f) noexcept { return f.data[1]; }

}  // namespace pvg::can
