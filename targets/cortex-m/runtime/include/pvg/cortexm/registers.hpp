// The few Armv7-M system registers the runtime touches (System Control Block and
// SysTick), by address. Same on every Cortex-M3/M4 part.
#pragma once

#include <cstdint>

namespace pvg::cortexm {

inline volatile std::uint32_t& reg(std::uint32_t address) noexcept {
  return *reinterpret_cast<volatile std::uint32_t*>(address);
}

namespace scb {
inline constexpr std::uint32_t kIcsr = 0xE000ED04;   // interrupt control and state
inline constexpr std::uint32_t kCcr = 0xE000ED14;    // configuration and control
inline constexpr std::uint32_t kShcsr = 0xE000ED24;  // system handler control and state
inline constexpr std::uint32_t kCfsr = 0xE000ED28;   // configurable fault status
inline constexpr std::uint32_t kHfsr = 0xE000ED2C;   // hard fault status
inline constexpr std::uint32_t kMmfar = 0xE000ED34;  // memory-manage fault address
inline constexpr std::uint32_t kBfar = 0xE000ED38;   // bus fault address
inline constexpr std::uint32_t kCpacr = 0xE000ED88;  // coprocessor access (FPU on/off)

inline constexpr std::uint32_t kIcsrPendSysTick = 1u << 26;
inline constexpr std::uint32_t kCcrDivByZeroTrap = 1u << 4;
inline constexpr std::uint32_t kShcsrMemFaultEnable = 1u << 16;
inline constexpr std::uint32_t kShcsrBusFaultEnable = 1u << 17;
inline constexpr std::uint32_t kShcsrUsageFaultEnable = 1u << 18;
// CFSR bits that mean the exception frame itself could not be pushed (stack overflow).
inline constexpr std::uint32_t kCfsrMemStackingError = 1u << 4;   // MSTKERR
inline constexpr std::uint32_t kCfsrBusStackingError = 1u << 12;  // STKERR
inline constexpr std::uint32_t kCfsrMmfarValid = 1u << 7;         // MMARVALID
inline constexpr std::uint32_t kCfsrBfarValid = 1u << 15;         // BFARVALID
}  // namespace scb

namespace mpu {  // PMSAv7
inline constexpr std::uint32_t kType = 0xE000ED90;
inline constexpr std::uint32_t kCtrl = 0xE000ED94;
inline constexpr std::uint32_t kRnr = 0xE000ED98;   // region number
inline constexpr std::uint32_t kRbar = 0xE000ED9C;  // region base address
inline constexpr std::uint32_t kRasr = 0xE000EDA0;  // region attributes and size

inline constexpr std::uint32_t kCtrlEnable = 1u << 0;
inline constexpr std::uint32_t kCtrlPrivilegedDefaultMap = 1u << 2;  // PRIVDEFENA
inline constexpr std::uint32_t kRasrEnable = 1u << 0;
inline constexpr std::uint32_t kRasrExecuteNever = 1u << 28;
// SIZE field: region of 2^(n+1) bytes; AP = 000 (no access) is the zero value.
constexpr std::uint32_t rasr_size(std::uint32_t log2_bytes) noexcept { return (log2_bytes - 1) << 1; }
}  // namespace mpu

namespace systick {
inline constexpr std::uint32_t kCtrl = 0xE000E010;
inline constexpr std::uint32_t kLoad = 0xE000E014;
inline constexpr std::uint32_t kVal = 0xE000E018;

inline constexpr std::uint32_t kCtrlEnable = 1u << 0;
inline constexpr std::uint32_t kCtrlInterrupt = 1u << 1;
inline constexpr std::uint32_t kCtrlCoreClock = 1u << 2;
inline constexpr std::uint32_t kCtrlCountFlag = 1u << 16;
inline constexpr std::uint32_t kMaxReload = 0x00FFFFFF;  // the counter is 24 bits wide
}  // namespace systick

// PRIMASK save/restore around a few instructions that must not be interrupted.
inline std::uint32_t disable_interrupts() noexcept {
  std::uint32_t primask;
  asm volatile("mrs %0, primask\n cpsid i" : "=r"(primask)::"memory");
  return primask;
}
inline void restore_interrupts(std::uint32_t primask) noexcept {
  asm volatile("msr primask, %0" ::"r"(primask) : "memory");
}

}  // namespace pvg::cortexm
