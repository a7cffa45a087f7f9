#include "pvg/cortexm/console.hpp"

#include <cmath>

#include "pvg/cortexm/board_io.hpp"

namespace pvg::cortexm {

void Console::put(char c) noexcept {
  if (used_ == kLine) flush();
  line_[used_++] = c;
}

void Console::flush() noexcept {
  if (used_ == 0) return;
  line_[used_] = '\0';
  board_write(line_);
  used_ = 0;
}

Console& Console::text(const char* s) noexcept {
  while (*s != '\0') put(*s++);
  return *this;
}

Console& Console::udec(std::uint64_t v) noexcept {
  char digits[20];
  int n = 0;
  do {
    digits[n++] = static_cast<char>('0' + v % 10);
    v /= 10;
  } while (v != 0);
  while (n > 0) put(digits[--n]);
  return *this;
}

Console& Console::dec(std::int64_t v) noexcept {
  if (v < 0) {
    put('-');
    return udec(~static_cast<std::uint64_t>(v) + 1);
  }
  return udec(static_cast<std::uint64_t>(v));
}

Console& Console::hex(std::uint32_t v, int digits) noexcept {
  text("0x");
  for (int shift = 4 * (digits - 1); shift >= 0; shift -= 4) {
    put("0123456789abcdef"[(v >> shift) & 0xF]);
  }
  return *this;
}

Console& Console::real(float v) noexcept {
  if (std::isnan(v)) return text("nan");
  if (std::signbit(v)) {
    put('-');
    v = -v;
  }
  if (std::isinf(v)) return text("inf");
  int exponent = 0;
  if (v != 0.0f) {
    // Bring v into [1, 10) with exact-enough float steps; 7 digits is all a float holds.
    while (v >= 1e8f) { v *= 1e-8f; exponent += 8; }
    while (v >= 10.0f) { v *= 0.1f; ++exponent; }
    while (v < 1e-8f) { v *= 1e8f; exponent -= 8; }
    while (v < 1.0f) { v *= 10.0f; --exponent; }
  }
  auto mantissa = static_cast<std::uint32_t>(v * 1e6f + 0.5f);
  if (mantissa >= 10000000u) {  // rounding carried into a new digit
    mantissa /= 10;
    ++exponent;
  }
  put(static_cast<char>('0' + mantissa / 1000000u));
  put('.');
  for (std::uint32_t div = 100000u; div > 0; div /= 10) put(static_cast<char>('0' + mantissa / div % 10));
  put('e');
  put(exponent < 0 ? '-' : '+');
  const int e = exponent < 0 ? -exponent : exponent;
  put(static_cast<char>('0' + e / 10));
  put(static_cast<char>('0' + e % 10));
  return *this;
}

Console& Console::endl() noexcept {
  put('\n');
  flush();
  return *this;
}

Console& console() noexcept {
  static constinit Console instance;
  return instance;
}

}  // namespace pvg::cortexm
