// Board bring-up image: proves what every other image takes for granted — .data copied,
// .bss zeroed, static constructors run, the FPU on (where there is one), float maths
// right, semihosting text and arguments, the SysTick clock monotonic across wraps (with
// interrupts on and off) and, under -icount, counting 1.6 SysTick cycles per
// instruction, which the timing image relies on. With the argument fault=KIND it
// instead triggers that fault, so a test can check the fault report (fault_probes.cpp).
#include <cmath>
#include <cstdint>
#include <cstring>

#include "checks.hpp"
#include "fault_probes.hpp"
#include "pvg/board/board.hpp"
#include "pvg/cortexm/console.hpp"
#include "pvg/cortexm/registers.hpp"
#include "pvg/cortexm/runtime.hpp"
#include "pvg/cortexm/semihosting.hpp"
#include "pvg/cortexm/systick_clock.hpp"

namespace {

using namespace pvg::cortexm;

std::uint32_t g_data_word = 0x1234ABCDu;  // lands in .data
std::uint32_t g_bss_words[64];            // lands in .bss

volatile std::uint32_t g_seed = 41;
int g_constructor_runs = 0;
struct NeedsConstructor {
  // Reads a volatile, so it cannot be constant-initialised: it must run from .init_array.
  NeedsConstructor() noexcept : value(g_seed + 1) { ++g_constructor_runs; }
  std::uint32_t value;
};
NeedsConstructor g_constructed;

// Reads the clock in a loop for at least `wraps` SysTick periods; false if it ever
// went backwards. Every other stretch runs with interrupts off, so the pending-wrap
// path of now_cycles() is taken too.
bool clock_monotonic(const SysTickClock& clock, int wraps) noexcept {
  const std::uint64_t end = clock.now_cycles() + static_cast<std::uint64_t>(wraps) * (systick::kMaxReload + 1);
  std::uint64_t last = clock.now_cycles();
  for (std::uint32_t i = 0; last < end; ++i) {
    const bool masked = ((i >> 14) & 1u) != 0;
    const std::uint32_t primask = masked ? disable_interrupts() : 0;
    const std::uint64_t now = clock.now_cycles();
    if (masked) restore_interrupts(primask);
    if (now < last) return false;
    last = now;
  }
  return true;
}

// SysTick cycles over a loop of exactly 2·n + 1 instructions (subs, bne; the last bne
// falls through), per instruction.
float systick_cycles_per_instruction(std::uint32_t n) noexcept {
  const float instructions = 2.0f * static_cast<float>(n);
  const std::uint32_t before = reg(systick::kVal);
  asm volatile(
      "1: subs %0, %0, #1\n"
      "   bne 1b\n"
      : "+r"(n)::"cc");
  const std::uint32_t after = reg(systick::kVal);
  const std::uint32_t elapsed = (before - after) & systick::kMaxReload;
  return static_cast<float>(elapsed) / instructions;
}

}  // namespace

int main() {
  char args[64];
  semihost::command_line(args, sizeof args);
  if (std::strncmp(args, "fault=", 6) == 0) return pvg::image_test::trigger_fault(args + 6);
  const bool icount6 = std::strcmp(args, "icount6") == 0;

  console().text("bring-up on ").text(pvg::board::kName).text(" (").text(pvg::board::kCore).text(")").endl();
  pvg::image_test::Checks checks(true);

  checks.check(g_data_word == 0x1234ABCDu, ".data holds its initial value");
  bool zero = true;
  for (std::uint32_t w : g_bss_words) zero = zero && w == 0;
  checks.check(zero, ".bss is zero");
  checks.check(g_constructor_runs == 1 && g_constructed.value == 42, "static constructor ran once");

  const std::uint32_t cpacr_fpu = (reg(scb::kCpacr) >> 20) & 0xF;
  checks.check(cpacr_fpu == (pvg::board::kHasFpu ? 0xFu : 0x0u), "FPU access (CPACR) matches the board");
  volatile float a = 1.5f;
  volatile float b = 2.25f;
  checks.check(a * b == 3.375f && std::sqrt(b) == 1.5f && std::fabs(std::exp(a) - 4.481689f) < 1e-6f,
               "float arithmetic, sqrtf and expf");

  checks.check(std::strcmp(args, "") == 0 || icount6, "semihosting command line");

  SysTickClock clock(pvg::board::kCoreClockHz);
  clock.start();
  const std::uint64_t t0 = clock.now_us();
  console().text("clock after start: ").udec(t0).text(" us").endl();
  // Without -icount SysTick follows host time (code translation included): be lenient.
  checks.check(t0 < (icount6 ? 100u : 100000u), "clock starts at zero");
  checks.check(clock_monotonic(clock, 3), "clock monotonic over 3 SysTick wraps");
  checks.check(clock.now_cycles() > 3ull * (systick::kMaxReload + 1), "clock counts wraps");

  if (icount6) {
    // -icount shift=6: 64 ns per instruction; SysTick at 25 MHz counts 40 ns steps.
    const float ratio = systick_cycles_per_instruction(1000000);
    console().text("SysTick cycles per instruction: ").real(ratio).endl();
    checks.check(std::fabs(ratio - 1.6f) < 0.001f, "SysTick counts 1.6 cycles per instruction");
  }

  const std::size_t stack = main_stack_used_bytes();
  console().text("main stack used: ").udec(stack).text(" of ").udec(main_stack_size_bytes()).text(" B").endl();
  checks.check(stack > 0 && stack < main_stack_size_bytes(), "stack paint finds the high-water mark");
  return checks.summary();
}
