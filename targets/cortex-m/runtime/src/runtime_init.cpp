// Everything the reset handler does between switching the FPU on and calling main,
// and what happens when main returns.
#include <cstdint>

#include "pvg/cortexm/console.hpp"
#include "pvg/cortexm/registers.hpp"
#include "pvg/cortexm/runtime.hpp"
#include "pvg/cortexm/board_io.hpp"

using InitFunction = void (*)();

extern "C" {
// From the linker script.
extern std::uint32_t __data_start[], __data_end[], __bss_start[], __bss_end[];
extern const std::uint32_t __data_load[];
extern std::uint32_t __main_stack_limit[], __main_stack_top[], __stack_guard_start[];
extern InitFunction __preinit_array_start[], __preinit_array_end[];
extern InitFunction __init_array_start[], __init_array_end[];

void pvg_runtime_init() noexcept;
[[noreturn]] void pvg_runtime_exit(int status) noexcept;
}

namespace {

constexpr std::uint32_t kStackPaint = 0x5AC3A55Cu;
// The words just below the live stack pointer are left alone while painting.
constexpr std::uint32_t kPaintMarginWords = 16;

constexpr std::uint32_t kGuardLog2Bytes = 10;  // PVG_STACK_GUARD_BYTES in mps2.ld

std::uint32_t* stack_pointer() noexcept {
  std::uint32_t* sp;
  asm volatile("mov %0, sp" : "=r"(sp));
  return sp;
}

}  // namespace

// Runs on the main stack before .data/.bss exist: it touches no global until they do.
extern "C" void pvg_runtime_init() noexcept {
  const std::uint32_t* src = __data_load;
  for (std::uint32_t* dst = __data_start; dst < __data_end;) *dst++ = *src++;
  for (std::uint32_t* dst = __bss_start; dst < __bss_end;) *dst++ = 0;

  std::uint32_t* const paint_end = stack_pointer() - kPaintMarginWords;
  for (std::uint32_t* w = __main_stack_limit; w < paint_end; ++w) *w = kStackPaint;

  // Report faults by their own names instead of all as HardFault, and trap integer
  // division by zero instead of returning 0.
  using namespace pvg::cortexm;
  reg(scb::kShcsr) |= scb::kShcsrMemFaultEnable | scb::kShcsrBusFaultEnable | scb::kShcsrUsageFaultEnable;
  reg(scb::kCcr) |= scb::kCcrDivByZeroTrap;

  // MPU region 0: no access to the guard below the main stack, so an overflow is a
  // MemManage fault. Everything else keeps the default memory map.
  if (((reg(mpu::kType) >> 8) & 0xFF) != 0) {
    reg(mpu::kRnr) = 0;
    reg(mpu::kRbar) = reinterpret_cast<std::uint32_t>(__stack_guard_start);
    reg(mpu::kRasr) = mpu::kRasrExecuteNever | mpu::rasr_size(kGuardLog2Bytes) | mpu::kRasrEnable;
    reg(mpu::kCtrl) = mpu::kCtrlEnable | mpu::kCtrlPrivilegedDefaultMap;
  }
  asm volatile("dsb\n isb" ::: "memory");

  for (InitFunction* f = __preinit_array_start; f < __preinit_array_end; ++f) (*f)();
  for (InitFunction* f = __init_array_start; f < __init_array_end; ++f) (*f)();
}

extern "C" void pvg_runtime_exit(int status) noexcept {
  using pvg::cortexm::kMaxFailureStatus;
  pvg::cortexm::console().flush();
  if (status < 0 || status > kMaxFailureStatus) status = kMaxFailureStatus;
  pvg::cortexm::board_exit(status);
}

namespace pvg::cortexm {

std::size_t main_stack_used_bytes() noexcept {
  const std::uint32_t* w = __main_stack_limit;
  while (w < __main_stack_top && *w == kStackPaint) ++w;
  return static_cast<std::size_t>(__main_stack_top - w) * sizeof(std::uint32_t);
}

void main_stack_repaint() noexcept {
  std::uint32_t* const paint_end = stack_pointer() - kPaintMarginWords;
  for (std::uint32_t* w = __main_stack_limit; w < paint_end; ++w) *w = kStackPaint;
}

std::size_t main_stack_size_bytes() noexcept {
  return static_cast<std::size_t>(__main_stack_top - __main_stack_limit) * sizeof(std::uint32_t);
}

bool main_stack_margin_kept() noexcept {
  return main_stack_used_bytes() + kMainStackMarginBytes <= main_stack_size_bytes();
}

}  // namespace pvg::cortexm
