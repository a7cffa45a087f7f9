// The frames of ISO 15765-2 (ISO-TP), normal addressing: the one definition of their
// protocol control information (PCI) bytes, used by the endpoint (isotp.hpp).
//
//   single frame (SF)        [0x0 | SF_DL (1..7)] data…             CAN_DL ≤ 8
//                            [0x00][SF_DL (8..62)] data…            CAN FD, CAN_DL > 8
//   first frame (FF)         [0x1 | FF_DL 11..8][FF_DL 7..0] data…  FF_DL ≤ 4095
//                            [0x10][0x00][FF_DL, 32 bit BE] data…   FF_DL > 4095 (escape)
//   consecutive frame (CF)   [0x2 | SN (0..15)] data…
//   flow control (FC)        [0x3 | FS][BS][STmin]                  FS: 0 CTS, 1 WAIT, 2 OVFLW
//
// The length fields are big-endian and share a byte with the PCI type nibble, which the
// little-endian wire records (pvg/wire/wire_io.hpp) do not express; the flow-control
// frame, three whole bytes, is a wire record.
#pragma once

#include <cstdint>

#include "pvg/wire/wire_io.hpp"

namespace pvg::can::isotp {

enum class PciType : std::uint8_t { single = 0, first = 1, consecutive = 2, flow_control = 3 };

enum class FlowStatus : std::uint8_t {
  continue_to_send = 0,  // CTS: send BS frames, STmin apart
  wait = 1,              // WAIT: the receiver is not ready; an FC follows
  overflow = 2,          // OVFLW: the message does not fit the receiver; abort
};

inline constexpr std::uint8_t kPciSingle = 0x00;
inline constexpr std::uint8_t kPciFirst = 0x10;
inline constexpr std::uint8_t kPciConsecutive = 0x20;
inline constexpr std::uint8_t kPciFlowControl = 0x30;

inline constexpr std::uint8_t kClassicDl = 8;            // CAN_DL of classic frames [bytes]
inline constexpr std::uint32_t kMax12BitLength = 4095;   // FF_DL without the escape [bytes]
inline constexpr std::uint8_t kFlowControlBytes = 3;     // FC PCI [bytes]
inline constexpr std::uint8_t kDefaultPadding = 0xCC;    // ISO 15765-2's recommended filler

constexpr PciType pci_type(std::uint8_t byte0) noexcept { return static_cast<PciType>(byte0 >> 4); }
constexpr std::uint8_t low_nibble(std::uint8_t byte0) noexcept { return byte0 & 0x0F; }

// Bytes of data a single frame of CAN_DL `dl` carries at most: 7 on classic frames, dl − 2
// (the escape form) above 8.
constexpr std::uint32_t single_frame_capacity(std::uint8_t dl) noexcept {
  return dl <= kClassicDl ? std::uint32_t{7} : std::uint32_t{dl} - 2U;
}
// PCI bytes of a first frame announcing `length` bytes.
constexpr std::uint8_t first_frame_pci_bytes(std::uint32_t length) noexcept {
  return length > kMax12BitLength ? std::uint8_t{6} : std::uint8_t{2};
}
// The smallest FF_DL a receiver with RX_DL `dl` accepts: anything shorter fits a single
// frame (ISO 15765-2: a shorter FF_DL is ignored).
constexpr std::uint32_t min_first_frame_length(std::uint8_t dl) noexcept {
  return single_frame_capacity(dl) + 1U;
}

// STmin on the wire: 0x00..0x7F milliseconds, 0xF1..0xF9 100..900 µs; the reserved values
// mean the longest, 127 ms (ISO 15765-2, 9.6.5.4).
constexpr std::uint32_t st_min_us(std::uint8_t raw) noexcept {
  if (raw <= 0x7F) return std::uint32_t{raw} * 1000U;
  if (raw >= 0xF1 && raw <= 0xF9) return std::uint32_t{raw - 0xF0U} * 100U;
  return 127'000U;
}
// The raw STmin closest above `us` (rounded up, so a receiver gets at least what it asks).
constexpr std::uint8_t st_min_raw(std::uint32_t us) noexcept {
  if (us == 0) return 0;
  if (us <= 900) return static_cast<std::uint8_t>(0xF0U + (us + 99U) / 100U);
  const std::uint32_t ms = (us + 999U) / 1000U;
  return static_cast<std::uint8_t>(ms > 0x7F ? 0x7FU : ms);
}

// The flow-control frame's three bytes.
struct FlowControlPayload {
  using IsWireRecord = void;
  std::uint8_t pci = kPciFlowControl;  // 0x30 | flow status
  std::uint8_t block_size = 0;         // CFs before the next FC; 0: no further FC
  std::uint8_t st_min = 0;             // minimum gap between CFs (st_min_us)
  template <typename Io, typename Self>
  static constexpr void fields(Io& io, Self& r) {
    io(r.pci, {"PCI"});
    io(r.block_size, {"BlockSize"});
    io(r.st_min, {"STmin"});
  }
};
static_assert(wire::size_of<FlowControlPayload>() == kFlowControlBytes);

}  // namespace pvg::can::isotp
