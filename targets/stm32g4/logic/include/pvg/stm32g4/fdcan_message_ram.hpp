// The STM32G4's FDCAN message RAM (RM0440, 44.3.3): a fixed layout of 212 words per
// instance, and the encoding of its elements — RX and TX buffers, standard and extended
// filters — as pure functions between hal::CanFrame and 32-bit words. Nothing here
// touches hardware; the driver copies words to and from the RAM.
//
//   offset  content                          elements × words
//   0x000   standard ID filters              28 × 1
//   0x070   extended ID filters               8 × 2
//   0x0B0   RX FIFO 0                         3 × 18
//   0x188   RX FIFO 1                         3 × 18
//   0x260   TX event FIFO                     3 × 2
//   0x278   TX buffers (FIFO/queue)           3 × 18
//   0x350   end (848 bytes)
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>

#include "pvg/hal/can.hpp"

namespace pvg::stm32g4::fdcan {

inline constexpr std::uint32_t kStandardFilterOffset = 0x000;
inline constexpr std::uint32_t kExtendedFilterOffset = 0x070;
inline constexpr std::uint32_t kRxFifo0Offset = 0x0B0;
inline constexpr std::uint32_t kRxFifo1Offset = 0x188;
inline constexpr std::uint32_t kTxEventFifoOffset = 0x260;
inline constexpr std::uint32_t kTxBufferOffset = 0x278;
inline constexpr std::uint32_t kMessageRamBytes = 0x350;
inline constexpr std::uint32_t kMessageRamStride = 0x400;  // between instances

inline constexpr int kStandardFilters = 28;
inline constexpr int kExtendedFilters = 8;
inline constexpr int kRxFifoElements = 3;
inline constexpr int kTxEventElements = 3;
inline constexpr int kTxBuffers = 3;
inline constexpr std::size_t kElementWords = 18;  // 2 header words + 64 data bytes
inline constexpr std::uint32_t kElementBytes = kElementWords * 4;

static_assert(kExtendedFilterOffset == kStandardFilterOffset + 4u * kStandardFilters);
static_assert(kRxFifo0Offset == kExtendedFilterOffset + 8u * kExtendedFilters);
static_assert(kRxFifo1Offset == kRxFifo0Offset + kElementBytes * kRxFifoElements);
static_assert(kTxEventFifoOffset == kRxFifo1Offset + kElementBytes * kRxFifoElements);
static_assert(kTxBufferOffset == kTxEventFifoOffset + 8u * kTxEventElements);
static_assert(kMessageRamBytes == kTxBufferOffset + kElementBytes * kTxBuffers);

using Element = std::array<std::uint32_t, kElementWords>;

// DLC ↔ payload length (ISO 11898-1): 0..8, then 12, 16, 20, 24, 32, 48, 64 (FD). A
// classic frame with DLC 9..15 carries 8 bytes.
constexpr std::uint32_t dlc_of(std::uint8_t length) noexcept {
  for (std::uint32_t dlc = 0; dlc < hal::kFdLengths.size(); ++dlc) {
    if (hal::kFdLengths[dlc] >= length) return dlc;
  }
  return 15;
}
constexpr std::uint8_t length_of(std::uint32_t dlc, bool fd) noexcept {
  if (!fd && dlc > 8) return 8;
  return hal::kFdLengths[dlc & 0xFu];
}

// Header word 0 of an RX or TX element: ESI (31), XTD (30), RTR (29), ID (28:0), a
// standard ID in bits 28:18.
constexpr std::uint32_t id_word(const hal::CanFrame& f) noexcept {
  return f.extended ? (1u << 30) | (f.id & hal::kMaxExtendedId) : (f.id & hal::kMaxStandardId) << 18;
}

// A TX buffer element (44.3.4, "Tx buffer element"): T1 is MM (31:24, the message
// marker echoed in the TX event FIFO), EFC (23, store a TX event), FDF (21), BRS (20),
// DLC (19:16). Data bytes little-endian from word 2. The frame must be valid
// (hal::is_valid): the driver checks before it encodes.
constexpr Element encode_tx(const hal::CanFrame& f, std::uint8_t marker = 0, bool store_event = false) noexcept {
  Element e{};
  e[0] = id_word(f);
  e[1] = (std::uint32_t{marker} << 24) | (store_event ? 1u << 23 : 0u) | (f.fd ? 1u << 21 : 0u) |
         (f.fd && f.bit_rate_switch ? 1u << 20 : 0u) | (dlc_of(f.length) << 16);
  for (std::size_t i = 0; i < f.length && i < hal::kMaxFdLength; ++i) {
    e[2 + i / 4] |= std::uint32_t{f.data[i]} << (8 * (i % 4));
  }
  return e;
}

// What an RX FIFO element holds besides the frame.
struct RxMeta {
  std::uint16_t timestamp = 0;     // RXTS (15:0): the timestamp counter at the start of frame
  std::uint8_t filter_index = 0;   // FIDX (30:24): the filter that matched
  bool accepted_non_matching = false;  // ANMF (31): no filter matched; the global filter took it
  bool error_passive_sender = false;   // ESI (R0 bit 31)
};

// An RX buffer element (44.3.4, "Rx buffer and FIFO element") back to a frame, or nullopt
// for a remote frame (the HAL carries data frames only; the app never asks for remote ones).
constexpr std::optional<hal::CanFrame> decode_rx(const Element& e, RxMeta* meta = nullptr) noexcept {
  const std::uint32_t r0 = e[0], r1 = e[1];
  if ((r0 & (1u << 29)) != 0) return std::nullopt;  // RTR
  hal::CanFrame f;
  f.extended = (r0 & (1u << 30)) != 0;
  f.id = f.extended ? r0 & hal::kMaxExtendedId : (r0 >> 18) & hal::kMaxStandardId;
  f.fd = (r1 & (1u << 21)) != 0;
  f.bit_rate_switch = f.fd && (r1 & (1u << 20)) != 0;
  f.length = length_of((r1 >> 16) & 0xFu, f.fd);
  for (std::size_t i = 0; i < f.length; ++i) {
    f.data[i] = static_cast<std::uint8_t>(e[2 + i / 4] >> (8 * (i % 4)));
  }
  if (meta != nullptr) {
    meta->timestamp = static_cast<std::uint16_t>(r1 & 0xFFFFu);
    meta->filter_index = static_cast<std::uint8_t>((r1 >> 24) & 0x7Fu);
    meta->accepted_non_matching = (r1 & (1u << 31)) != 0;
    meta->error_passive_sender = (r0 & (1u << 31)) != 0;
  }
  return f;
}

// Where a filter sends what it matches (SFEC/EFEC, 3 bits).
enum class FilterAction : std::uint32_t {
  disable = 0,  // the element is off
  fifo0 = 1,    // store in RX FIFO 0
  fifo1 = 2,    // store in RX FIFO 1
  reject = 3,   // reject the ID
};
// How a filter matches (SFT/EFT, 2 bits).
enum class FilterType : std::uint32_t {
  range = 0,    // id1 ≤ ID ≤ id2
  dual = 1,     // ID = id1 or ID = id2
  classic = 2,  // ID & id2 (the mask) = id1 & id2
};

// A standard filter element (one word): SFT (31:30), SFEC (29:27), SFID1 (26:16), SFID2 (10:0).
constexpr std::uint32_t standard_filter(FilterType type, FilterAction action, std::uint32_t id1, std::uint32_t id2) noexcept {
  return (static_cast<std::uint32_t>(type) << 30) | (static_cast<std::uint32_t>(action) << 27) |
         ((id1 & hal::kMaxStandardId) << 16) | (id2 & hal::kMaxStandardId);
}
// SFT = 3: the element is disabled (whatever else it says).
inline constexpr std::uint32_t kStandardFilterDisabled = 3u << 30;

// An extended filter element (two words): F0 = EFEC (31:29), EFID1 (28:0); F1 = EFT
// (31:30), EFID2 (28:0).
constexpr std::array<std::uint32_t, 2> extended_filter(FilterType type, FilterAction action, std::uint32_t id1,
                                                        std::uint32_t id2) noexcept {
  return {(static_cast<std::uint32_t>(action) << 29) | (id1 & hal::kMaxExtendedId),
          (static_cast<std::uint32_t>(type) << 30) | (id2 & hal::kMaxExtendedId)};
}

// Does a standard filter word match this ID, and where does it send it? (The
// controller's acceptance rule for one element, RM0440 44.3.3 "Acceptance filter",
// used by the host model; the first enabled element that matches decides.)
constexpr std::optional<FilterAction> standard_filter_match(std::uint32_t word, std::uint32_t id) noexcept {
  const std::uint32_t type = word >> 30, action = (word >> 27) & 7u;
  const std::uint32_t id1 = (word >> 16) & hal::kMaxStandardId, id2 = word & hal::kMaxStandardId;
  if (type == 3 || action == 0) return std::nullopt;
  bool match = false;
  if (type == 0) match = id1 <= id && id <= id2;
  if (type == 1) match = id == id1 || id == id2;
  if (type == 2) match = (id & id2) == (id1 & id2);
  if (!match || action > 3) return std::nullopt;  // priority actions (4..6) are not used by pvg
  return static_cast<FilterAction>(action);
}

}  // namespace pvg::stm32g4::fdcan
