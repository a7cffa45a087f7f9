// Arm semihosting (bkpt 0xab): text out and exit status to the debugger or QEMU.
// Test images only: on a board without a debugger attached the bkpt is a HardFault.
#pragma once

#include <cstddef>

namespace pvg::cortexm::semihost {

// Exit statuses. A test image exits with its failed-check count, so counts saturate one
// below the fault status to keep the two apart (and away from 0 after the host's 8 bits).
inline constexpr int kExitFault = 255;
inline constexpr int kMaxFailureStatus = 254;

// SYS_WRITE0: a zero-terminated string.
void write(const char* text) noexcept;

// SYS_EXIT_EXTENDED (application exit with this status); never returns.
[[noreturn]] void exit(int status) noexcept;

// SYS_GET_CMDLINE: the arguments QEMU was given (-semihosting-config arg=...), zero
// terminated. Returns false, with `out` empty, when there are none or they do not fit.
bool command_line(char* out, std::size_t size) noexcept;

}  // namespace pvg::cortexm::semihost
