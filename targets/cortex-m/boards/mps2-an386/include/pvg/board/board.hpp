// Board: Arm MPS2 FPGA image AN386 as QEMU models it (-M mps2-an386): Cortex-M4 with single-precision FPU: runs the float core.
// Code SRAM 4 MiB at 0x0, data SRAM 4 MiB at 0x20000000, SysTick on the 25 MHz core clock.
#pragma once

#include <cstdint>

namespace pvg::board {

inline constexpr const char* kName = "mps2-an386";
inline constexpr const char* kCore = "Cortex-M4F";
inline constexpr bool kHasFpu = true;
inline constexpr std::uint32_t kCoreClockHz = 25'000'000;  // [Hz], what SysTick counts

}  // namespace pvg::board
