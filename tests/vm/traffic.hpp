// The bus traffic the harness's own VM tests produce, defined once for the guest
// programs that send it (can_traffic) and the host checker that reads the candump log
// back (check_traffic_log):
//  - a vocabulary: one frame of every shape the log format has;
//  - the frames a test injects with cansend;
//  - a toy cyclic protocol between a "master" and two "drives" in separate processes,
//    shaped like the real controller's (requests/responses at start-up, a start
//    command, then SYNC → one feedback per drive → one FD command frame per cycle).
#pragma once

#include <array>
#include <optional>
#include <string_view>

#include "pvg/canlog/checker.hpp"
#include "pvg/canlog/frame.hpp"

namespace pvg::vmtest::traffic {

// In cansend / candump -L syntax. The error frame is CAN_ERR_FLAG | CAN_ERR_BUSOFF.
inline constexpr std::array<std::string_view, 11> kVocabulary = {
    "0F0#0011223344556677",  // classic, 8 bytes
    "7FF#",                  // classic, empty, highest standard id
    "1ABCDE0F#C0FFEE",       // extended
    "123#R",                 // remote, length 0
    "456#R8",                // remote, length 8
    "1ABCDE0F#R2",           // extended remote
    "321##0A0A1A2A3A4A5A6A7",  // FD, 8 bytes, no bit-rate switch
    "322##1000102030405060708090A0B",  // FD, 12 bytes, BRS
    "323##2",                // FD, empty, ESI
    "324##1000102030405060708090A0B0C0D0E0F101112131415161718191A1B1C1D1E1F202122232425262728292A2B2C2D2E2F303132333435363738393A3B3C3D3E3F",  // FD, 64 bytes
    "20000040#0000000000000000",  // error frame: bus-off
};

// Injected with cansend while `can_traffic expect-injected` listens.
inline constexpr std::array<std::string_view, 2> kInjected = {
    "5A1#C0FFEE00",
    "1F334455##1DEADBEEF0102030405060708",
};

// ---- The toy cyclic protocol.
inline constexpr unsigned kNodes = 2;                // drives 1 and 2
inline constexpr unsigned kCycles = 40;
inline constexpr long kPeriodUs = 5000;              // SYNC period [µs]
inline constexpr std::uint32_t kNmt = 0x000;         // [command, node 0 = all]
inline constexpr std::uint8_t kNmtStart = 0x01;
inline constexpr std::uint8_t kNmtStop = 0x02;
inline constexpr std::uint32_t kSync = 0x080;        // classic, empty
inline constexpr std::uint32_t kFeedbackBase = 0x180;  // + node, classic, 4 bytes: cycle counter
inline constexpr std::uint32_t kCommand = 0x200;     // FD + BRS, 8 bytes per drive
inline constexpr std::uint8_t kCommandLength = 16;
inline constexpr std::uint32_t kResponseBase = 0x580;  // + node, classic, 8 bytes: the request echoed
inline constexpr std::uint32_t kRequestBase = 0x600;   // + node, classic, 8 bytes
inline constexpr std::uint8_t kFeedbackLength = 4;
inline constexpr std::uint8_t kRequestLength = 8;

// The toy protocol's frames by kind; anything else is undefined.
inline std::optional<canlog::Kind> classify(const canlog::Frame& f) {
  if (f.error || f.remote || f.extended) return std::nullopt;
  auto node_of = [](std::uint32_t id, std::uint32_t base) { return id > base && id <= base + kNodes ? id - base : 0u; };
  if (!f.fd) {
    if (f.id == kNmt && f.length == 2 && f.data[1] == 0) {
      if (f.data[0] == kNmtStart) return canlog::Kind{"START", 0};
      if (f.data[0] == kNmtStop) return canlog::Kind{"STOP", 0};
    }
    if (f.id == kSync && f.length == 0) return canlog::Kind{"SYNC", 0};
    if (unsigned n = node_of(f.id, kFeedbackBase); n && f.length == kFeedbackLength) return canlog::Kind{"FEEDBACK", n};
    if (unsigned n = node_of(f.id, kRequestBase); n && f.length == kRequestLength) return canlog::Kind{"REQUEST", n};
    if (unsigned n = node_of(f.id, kResponseBase); n && f.length == kRequestLength) return canlog::Kind{"RESPONSE", n};
    return std::nullopt;
  }
  if (f.id == kCommand && f.bit_rate_switch && f.length == kCommandLength) return canlog::Kind{"COMMAND", 0};
  return std::nullopt;
}

}  // namespace pvg::vmtest::traffic
