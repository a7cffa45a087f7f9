#include "pvg/cortexm/semihosting.hpp"

#include <cstdint>

namespace pvg::cortexm::semihost {
namespace {

enum class Op : std::uint32_t {
  write0 = 0x04,
  get_cmdline = 0x15,
  exit = 0x18,
  exit_extended = 0x20,
};
constexpr std::uint32_t kApplicationExit = 0x20026;  // ADP_Stopped_ApplicationExit

std::uint32_t call(Op op, const void* argument) noexcept {
  register std::uint32_t r0 asm("r0") = static_cast<std::uint32_t>(op);
  register const void* r1 asm("r1") = argument;
  asm volatile("bkpt 0xab" : "+r"(r0) : "r"(r1) : "memory");
  return r0;
}

}  // namespace

void write(const char* text) noexcept { call(Op::write0, text); }

void exit(int status) noexcept {
  const std::uint32_t block[2] = {kApplicationExit, static_cast<std::uint32_t>(status)};
  call(Op::exit_extended, block);
  // A host without the extension: the plain exit keeps only success or failure.
  call(Op::exit, reinterpret_cast<const void*>(status == 0 ? kApplicationExit : 0x20024u));
  for (;;) asm volatile("wfi");
}

bool command_line(char* out, std::size_t size) noexcept {
  if (size == 0) return false;
  out[0] = '\0';
  std::uint32_t block[2] = {reinterpret_cast<std::uint32_t>(out), static_cast<std::uint32_t>(size)};
  if (call(Op::get_cmdline, block) != 0) {
    out[0] = '\0';
    return false;
  }
  return out[0] != '\0';
}

}  // namespace pvg::cortexm::semihost
