// Line-buffered text output over semihosting, with the few number formats the test
// images print. No printf: newlib's would pull in malloc and the syscalls.
#pragma once

#include <cstddef>
#include <cstdint>

namespace pvg::cortexm {

class Console {
 public:
  Console& text(const char* s) noexcept;
  Console& dec(std::int64_t v) noexcept;
  Console& udec(std::uint64_t v) noexcept;
  Console& hex(std::uint32_t v, int digits = 8) noexcept;  // 0x-prefixed, zero padded
  // Scientific notation with 7 significant digits (d.dddddde±XX), computed in float only
  // so that the M4F build never needs double arithmetic; nan and ±inf by name.
  Console& real(float v) noexcept;
  Console& endl() noexcept;  // ends the line and writes it out
  void flush() noexcept;

 private:
  void put(char c) noexcept;
  static constexpr std::size_t kLine = 160;
  char line_[kLine + 1]{};
  std::size_t used_ = 0;
};

Console& console() noexcept;

}  // namespace pvg::cortexm
