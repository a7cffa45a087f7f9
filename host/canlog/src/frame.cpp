#include "pvg/canlog/frame.hpp"

#include <algorithm>

namespace pvg::canlog {

namespace {
constexpr std::uint32_t kErrorFlag = 0x20000000;  // CAN_ERR_FLAG as candump prints it
constexpr char kHex[] = "0123456789ABCDEF";

void append_hex(std::string& out, std::uint32_t value, int digits) {
  for (int shift = (digits - 1) * 4; shift >= 0; shift -= 4) out += kHex[(value >> shift) & 0xF];
}
}  // namespace

bool operator==(const Frame& a, const Frame& b) noexcept {
  if (a.id != b.id || a.extended != b.extended || a.remote != b.remote || a.error != b.error ||
      a.fd != b.fd || a.bit_rate_switch != b.bit_rate_switch || a.error_passive != b.error_passive ||
      a.length != b.length || a.len8_dlc != b.len8_dlc) {
    return false;
  }
  if (a.remote) return true;
  return std::equal(a.data.begin(), a.data.begin() + a.length, b.data.begin());
}

bool is_fd_length(unsigned length) noexcept {
  return length <= 8 || length == 12 || length == 16 || length == 20 || length == 24 ||
         length == 32 || length == 48 || length == 64;
}

std::string format_frame(const Frame& frame) {
  std::string out;
  append_frame(out, frame);
  return out;
}

void append_frame(std::string& out, const Frame& frame) {
  if (frame.error) {
    append_hex(out, frame.id | kErrorFlag, 8);
  } else {
    append_hex(out, frame.id, frame.extended ? 8 : 3);
  }
  out += '#';
  if (frame.fd) {
    out += '#';
    unsigned flags = (frame.bit_rate_switch ? kFdBitRateSwitch : 0u) | (frame.error_passive ? kFdErrorPassive : 0u);
    out += kHex[flags];
  } else if (frame.remote) {
    out += 'R';
    if (frame.length > 0) out += kHex[frame.length & 0xF];
  }
  if (!frame.remote) {
    for (std::uint8_t i = 0; i < frame.length; ++i) append_hex(out, frame.data[i], 2);
  }
  if (!frame.fd && frame.len8_dlc != 0) {
    out += '_';
    out += kHex[frame.len8_dlc & 0xF];
  }
}

}  // namespace pvg::canlog
