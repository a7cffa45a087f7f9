// Where the runtime's text goes and how an image ends: the one thing that differs
// between a QEMU board (semihosting: board_io_semihosting.cpp) and a real part with no
// debugger attached (a UART and a reset: targets/stm32g4). The console, the fault
// report and the runtime's exit call these; each board links exactly one definition.
#pragma once

namespace pvg::cortexm {

// Exit statuses. A test image exits with its failed-check count, so counts saturate one
// below the fault status to keep the two apart (and away from 0 after the host's 8 bits).
inline constexpr int kExitFault = 255;
inline constexpr int kMaxFailureStatus = 254;

// A zero-terminated line of text (the console's, already formatted). Blocks until it is
// out: the runtime writes only at start-up, in test images, and in the fault report.
void board_write(const char* text) noexcept;

// The image is done (main returned) or faulted (kExitFault). Never returns.
[[noreturn]] void board_exit(int status) noexcept;

}  // namespace pvg::cortexm
