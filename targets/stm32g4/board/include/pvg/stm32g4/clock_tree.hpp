// The clock tree of the NUCLEO-G474RE: 170 MHz system clock in range 1 boost mode, from
// the board's 24 MHz HSE crystal (X3), or from HSI16 when the crystal does not start.
//   PLL input 24 MHz / M 6 (HSE) or 16 MHz / M 4 (HSI16) = 4 MHz, VCO × N 85 = 340 MHz,
//   R / 2 = 170 MHz SYSCLK = HCLK = PCLK1 = PCLK2, Q / 2 = 170 MHz FDCAN kernel clock.
// Flash: 4 wait states with prefetch and the ART instruction and data caches (RM0440
// 5.3.3). Boost mode: PWR_CR5.R1MODE = 0 before the switch, and the AHB prescaler at 2
// for the switch itself, back to 1 a microsecond later (RM0440 6.1.5).
#pragma once

#include <cstdint>

namespace pvg::stm32g4 {

inline constexpr std::uint32_t kSysclkHz = 170'000'000;
inline constexpr std::uint32_t kPclk1Hz = kSysclkHz;
inline constexpr std::uint32_t kFdcanKernelHz = 170'000'000;
inline constexpr std::uint32_t kHseHz = 24'000'000;

enum class ClockSource : std::uint8_t {
  hse,        // the crystal
  hsi16,      // the crystal did not start within the wait: the internal RC, ±1 % — outside
              // CAN's oscillator tolerance at 1 Mbit/s with 5 Mbit/s data; the boot log says so
  not_locked, // the PLL did not lock: still on HSI16 at 16 MHz
};

// Runs once, first thing in main. Bounded waits; never faults.
ClockSource configure_clock_tree() noexcept;

const char* to_string(ClockSource s) noexcept;

}  // namespace pvg::stm32g4
