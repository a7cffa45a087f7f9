// The STM32G474's flash interface registers (RM0440 rev. 8, 5.7), for the bank-2 driver
// (g4_flash.hpp) and the clock set-up's wait states. Written out from the manual.
#pragma once

#include <cstdint>

namespace pvg::stm32g4 {

namespace flash {  // 5.7 (base 0x4002 2000)
inline constexpr std::uint32_t kBase = 0x4002'2000;
inline constexpr std::uint32_t kAcr = kBase + 0x00;
inline constexpr std::uint32_t kKeyr = kBase + 0x08;
inline constexpr std::uint32_t kSr = kBase + 0x10;
inline constexpr std::uint32_t kCr = kBase + 0x14;
inline constexpr std::uint32_t kEccr = kBase + 0x18;
inline constexpr std::uint32_t kOptr = kBase + 0x20;
// ACR: LATENCY (3:0) wait states, PRFTEN (8), ICEN (9), DCEN (10): the ART accelerator.
inline constexpr std::uint32_t kLatencyMask = 0xFu, kPrefetch = 1u << 8, kICache = 1u << 9, kDCache = 1u << 10;
// At 170 MHz in range 1 boost: 4 wait states (5.3.3, table 29).
inline constexpr std::uint32_t kLatency170MHz = 4;
inline constexpr std::uint32_t kKey1 = 0x4567'0123, kKey2 = 0xCDEF'89AB;
// SR
inline constexpr std::uint32_t kEop = 1u << 0, kOperr = 1u << 1, kProgerr = 1u << 3, kWrperr = 1u << 4,
                               kPgaerr = 1u << 5, kSizerr = 1u << 6, kPgserr = 1u << 7, kMiserr = 1u << 8,
                               kFasterr = 1u << 9, kRderr = 1u << 14, kOptverr = 1u << 15, kBsy = 1u << 16;
inline constexpr std::uint32_t kErrors =
    kOperr | kProgerr | kWrperr | kPgaerr | kSizerr | kPgserr | kMiserr | kFasterr | kRderr | kOptverr;
// CR: PG (0), PER (1), PNB (9:3) page in its bank, BKER (11) bank 2, STRT (16), LOCK (31).
inline constexpr std::uint32_t kPg = 1u << 0, kPer = 1u << 1, kBker = 1u << 11, kStrt = 1u << 16, kLock = 1u << 31;
constexpr std::uint32_t pnb(std::uint32_t page) noexcept { return (page & 0x7Fu) << 3; }
// ECCR: ECCC (30) corrected, ECCD (31) detected (double error: an NMI).
inline constexpr std::uint32_t kEccCorrected = 1u << 30, kEccDetected = 1u << 31;
// OPTR: DBANK (22): dual-bank mode, 2 × 256 KiB of 2 KiB pages on the 512 KiB part.
inline constexpr std::uint32_t kDualBank = 1u << 22;
}  // namespace flash

}  // namespace pvg::stm32g4
