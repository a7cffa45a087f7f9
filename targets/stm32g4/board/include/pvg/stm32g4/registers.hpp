// The STM32G474's registers the board code uses besides the FDCAN's: addresses and
// fields from RM0440 (rev. 8) and the STM32G474 datasheet's memory map, written out here
// (no vendor header). Chapter numbers are RM0440's.
#pragma once

#include <cstdint>

#include "pvg/stm32g4/registers_flash.hpp"

namespace pvg::stm32g4 {

// Volatile access to a memory-mapped register.
inline volatile std::uint32_t& mmio(std::uint32_t address) noexcept {
  return *reinterpret_cast<volatile std::uint32_t*>(address);
}
// One read, for its side effect: an RCC enable has reached the peripheral once a read
// of the enable register returns (RM0440 7.2.17: a delay after enabling a clock).
inline void read_back(std::uint32_t address) noexcept {
  [[maybe_unused]] const std::uint32_t value = mmio(address);
}

namespace rcc {  // 7.4 (base 0x4002 1000)
inline constexpr std::uint32_t kBase = 0x4002'1000;
inline constexpr std::uint32_t kCr = kBase + 0x00;
inline constexpr std::uint32_t kCfgr = kBase + 0x08;
inline constexpr std::uint32_t kPllcfgr = kBase + 0x0C;
inline constexpr std::uint32_t kAhb2enr = kBase + 0x4C;
inline constexpr std::uint32_t kApb1enr1 = kBase + 0x58;
inline constexpr std::uint32_t kCcipr = kBase + 0x88;
inline constexpr std::uint32_t kCsr = kBase + 0x94;
// CR
inline constexpr std::uint32_t kHseOn = 1u << 16, kHseReady = 1u << 17, kPllOn = 1u << 24, kPllReady = 1u << 25;
// CFGR: SW (1:0) and SWS (3:2): 3 = PLL; HPRE (7:4): 0 = /1, 8 = /2.
inline constexpr std::uint32_t kSwPll = 3, kSwsPll = 3u << 2, kHpreDiv2 = 8u << 4, kHpreMask = 0xFu << 4;
// PLLCFGR: PLLSRC (1:0), PLLM (7:4) = M − 1, PLLN (14:8), PLLQEN (20), PLLQ (22:21) = Q/2 − 1,
// PLLREN (24), PLLR (26:25) = R/2 − 1.
enum class PllSource : std::uint32_t { hsi16 = 2, hse = 3 };
constexpr std::uint32_t pllcfgr(PllSource source, std::uint32_t m, std::uint32_t n, std::uint32_t q,
                                std::uint32_t r) noexcept {
  return static_cast<std::uint32_t>(source) | ((m - 1) << 4) | (n << 8) | (1u << 20) | ((q / 2 - 1) << 21) |
         (1u << 24) | ((r / 2 - 1) << 25);
}
// AHB2ENR / APB1ENR1 clock enables.
inline constexpr std::uint32_t kGpioaEn = 1u << 0;
inline constexpr std::uint32_t kTim2En = 1u << 0, kUsart2En = 1u << 17, kFdcanEn = 1u << 25, kPwrEn = 1u << 28;
// CCIPR: FDCANSEL (25:24) 1 = PLL "Q"; USART2SEL (3:2) 0 = PCLK1.
inline constexpr std::uint32_t kFdcanSelMask = 3u << 24, kFdcanSelHse = 0u << 24, kFdcanSelPllq = 1u << 24;
// CSR: reset flags (31:25), cleared by RMVF (23).
inline constexpr std::uint32_t kRemoveResetFlags = 1u << 23;
inline constexpr std::uint32_t kIwdgResetFlag = 1u << 29, kSoftwareResetFlag = 1u << 28;
}  // namespace rcc

namespace pwr {  // 6.4 (base 0x4000 7000)
inline constexpr std::uint32_t kCr5 = 0x4000'7000 + 0x80;
inline constexpr std::uint32_t kR1Mode = 1u << 8;  // 0: range 1 boost mode (up to 170 MHz)
}  // namespace pwr


namespace gpio {  // 9.4 (port A at 0x4800 0000)
inline constexpr std::uint32_t kPortA = 0x4800'0000;
inline constexpr std::uint32_t kModer = 0x00, kOspeedr = 0x08, kPupdr = 0x0C, kAfrl = 0x20, kAfrh = 0x24;
}  // namespace gpio

namespace usart2 {  // 37.8 (base 0x4000 4400)
inline constexpr std::uint32_t kBase = 0x4000'4400;
inline constexpr std::uint32_t kCr1 = kBase + 0x00, kBrr = kBase + 0x0C, kIsr = kBase + 0x1C, kTdr = kBase + 0x28;
inline constexpr std::uint32_t kUe = 1u << 0, kRe = 1u << 2, kTe = 1u << 3;
inline constexpr std::uint32_t kTxe = 1u << 7, kTc = 1u << 6;  // ISR: TDR empty, transmission complete
}  // namespace usart2

namespace iwdg {  // 41.4 (base 0x4000 3000), clocked by LSI (32 kHz)
inline constexpr std::uint32_t kBase = 0x4000'3000;
inline constexpr std::uint32_t kKr = kBase + 0x00, kPr = kBase + 0x04, kRlr = kBase + 0x08, kSr = kBase + 0x0C;
inline constexpr std::uint32_t kStart = 0xCCCC, kReload = 0xAAAA, kUnlock = 0x5555;
inline constexpr std::uint32_t kLsiHz = 32'000;
}  // namespace iwdg

namespace tim2 {  // 29.4 (base 0x4000 0000): a 32-bit general-purpose timer
inline constexpr std::uint32_t kBase = 0x4000'0000;
inline constexpr std::uint32_t kCr1 = kBase + 0x00, kEgr = kBase + 0x14, kCnt = kBase + 0x24, kPsc = kBase + 0x28,
                               kArr = kBase + 0x2C;
inline constexpr std::uint32_t kCen = 1u << 0, kUg = 1u << 0;
}  // namespace tim2

namespace dwt {  // Armv7-M architecture: the data watchpoint and trace unit's cycle counter
inline constexpr std::uint32_t kDemcr = 0xE000'EDFC, kCtrl = 0xE000'1000, kCyccnt = 0xE000'1004;
inline constexpr std::uint32_t kTraceEnable = 1u << 24, kCycleCounterEnable = 1u << 0;
}  // namespace dwt

namespace scb {
inline constexpr std::uint32_t kAircr = 0xE000'ED0C;
inline constexpr std::uint32_t kSystemReset = (0x05FAu << 16) | (1u << 2);  // VECTKEY | SYSRESETREQ
inline constexpr std::uint32_t kNvicIser0 = 0xE000'E100;
}  // namespace scb

// Interrupt numbers (RM0440 table 97).
inline constexpr int kIrqFdcan1It0 = 21;

}  // namespace pvg::stm32g4
