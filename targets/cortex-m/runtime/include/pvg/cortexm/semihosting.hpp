// Arm semihosting (bkpt 0xab): text out and exit status to the debugger or QEMU.
// Test images only: on a board without a debugger attached the bkpt is a HardFault.
#pragma once

#include <cstddef>

#include "pvg/cortexm/board_io.hpp"

namespace pvg::cortexm::semihost {

// Exit statuses: the board's (board_io.hpp), which QEMU passes on as its own.
using cortexm::kExitFault;
using cortexm::kMaxFailureStatus;

// SYS_WRITE0: a zero-terminated string.
void write(const char* text) noexcept;

// SYS_EXIT_EXTENDED (application exit with this status); never returns.
[[noreturn]] void exit(int status) noexcept;

// SYS_GET_CMDLINE: the arguments QEMU was given (-semihosting-config arg=...), zero
// terminated. Returns false, with `out` empty, when there are none or they do not fit.
bool command_line(char* out, std::size_t size) noexcept;

}  // namespace pvg::cortexm::semihost
