#include "pvg/cortexm/systick_clock.hpp"

#include "pvg/cortexm/registers.hpp"

namespace {
// Written only by the SysTick handler; read with interrupts off.
volatile std::uint64_t g_wraps = 0;
}  // namespace

extern "C" void pvg_systick_handler() { g_wraps = g_wraps + 1; }

namespace pvg::cortexm {

void SysTickClock::start() noexcept {
  using namespace systick;
  reg(kCtrl) = 0;
  reg(kLoad) = kMaxReload;
  reg(kVal) = 0;  // any write clears the counter; it reloads on the next clock
  reg(kCtrl) = kCtrlCoreClock | kCtrlEnable;
  while (reg(kVal) == 0) {
  }
  g_wraps = 0;
  reg(kCtrl) = kCtrlCoreClock | kCtrlInterrupt | kCtrlEnable;
}

std::uint64_t SysTickClock::now_cycles() const noexcept {
  using namespace systick;
  const std::uint32_t primask = disable_interrupts();
  std::uint64_t wraps = g_wraps;
  std::uint32_t value = reg(kVal);
  // Reached zero but the handler has not run yet (interrupts off, or just pending).
  // Once the counter has reloaded (reads high again) the wrap is counted here; until
  // then the old period is still running and the value read stands.
  if ((reg(scb::kIcsr) & scb::kIcsrPendSysTick) != 0) {
    const std::uint32_t again = reg(kVal);
    if (again > kMaxReload / 2) {
      value = again;
      ++wraps;
    }
  }
  restore_interrupts(primask);
  return wraps * (std::uint64_t{kMaxReload} + 1) + (kMaxReload - value);
}

}  // namespace pvg::cortexm
