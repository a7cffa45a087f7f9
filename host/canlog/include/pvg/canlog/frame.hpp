// One CAN frame as can-utils writes it in a log (`candump -L`) and reads it on the
// command line (`cansend`): the identifier and its kind, the payload, and the flags
// that decide how it travelled (classic or FD, bit-rate switch, error state).
#pragma once

#include <array>
#include <cstdint>
#include <string>

namespace pvg::canlog {

inline constexpr std::uint32_t kMaxStandardId = 0x7FF;
inline constexpr std::uint32_t kMaxExtendedId = 0x1FFFFFFF;
inline constexpr std::uint8_t kMaxClassicLength = 8;
inline constexpr std::uint8_t kMaxFdLength = 64;

// Linux's canfd_frame.flags bits as candump prints them after "##".
inline constexpr std::uint8_t kFdBitRateSwitch = 0x01;  // CANFD_BRS
inline constexpr std::uint8_t kFdErrorPassive = 0x02;   // CANFD_ESI
inline constexpr std::uint8_t kFdFormat = 0x04;         // CANFD_FDF (set by kernels >= 6.0)

struct Frame {
  std::uint32_t id = 0;          // identifier; for an error frame, its error class bits
  bool extended = false;         // 29-bit identifier
  bool remote = false;           // remote transmission request (classic only)
  bool error = false;            // error frame (CAN_ERR_FLAG): id holds CAN_ERR_* classes
  bool fd = false;               // CAN FD format
  bool bit_rate_switch = false;  // FD: data phase at the data bit rate
  bool error_passive = false;    // FD: the sender was error-passive (ESI)
  std::uint8_t length = 0;       // payload bytes (remote: the requested length)
  std::uint8_t len8_dlc = 0;     // classic, length 8: a DLC of 9..15 when it was sent so; else 0
  std::array<std::uint8_t, kMaxFdLength> data{};

  // Same frame on the wire: flags, length and the payload bytes in use (a remote
  // frame's payload is not compared: it has none).
  friend bool operator==(const Frame& a, const Frame& b) noexcept;
};

// True when `length` is a payload size a CAN FD frame can have (0..8, 12, 16, 20, 24,
// 32, 48, 64).
bool is_fd_length(unsigned length) noexcept;

// The frame in candump -L / cansend syntax: "123#DEADBEEF", "1ABCDE0F#", "123#R4",
// "123##1DEADBEEF", "20000004#0000080000000000" (error frame). Identifiers are upper-case
// hex, 3 digits standard and 8 digits extended or error.
std::string format_frame(const Frame& frame);
void append_frame(std::string& out, const Frame& frame);  // the same, appended to out

}  // namespace pvg::canlog
