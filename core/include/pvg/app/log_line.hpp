// A fixed-size log line built without printf (the firmware links no printf family).
#pragma once

#include <cstdint>
#include <string_view>

namespace pvg::app {

class LogLine {
 public:
  LogLine& operator<<(std::string_view s) noexcept {
    for (char c : s) put(c);
    return *this;
  }
  LogLine& operator<<(const char* s) noexcept { return *this << std::string_view(s); }
  LogLine& operator<<(std::uint32_t v) noexcept {
    char digits[10];
    int n = 0;
    do {
      digits[n++] = static_cast<char>('0' + v % 10);
      v /= 10;
    } while (v != 0 && n < 10);
    while (n > 0) put(digits[--n]);
    return *this;
  }
  LogLine& hex(std::uint32_t v, int width) noexcept {
    put('0');
    put('x');
    for (int i = width - 1; i >= 0; --i) put("0123456789ABCDEF"[(v >> (4 * i)) & 0xFu]);
    return *this;
  }
  std::string_view view() const noexcept { return {buf_, static_cast<std::size_t>(len_)}; }

 private:
  void put(char c) noexcept {
    if (len_ < kSize) buf_[len_++] = c;
  }
  static constexpr int kSize = 120;
  char buf_[kSize] = {};
  int len_ = 0;
};

}  // namespace pvg::app
