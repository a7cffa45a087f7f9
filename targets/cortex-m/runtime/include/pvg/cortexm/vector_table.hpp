// The Armv7-M vector table's shape, shared by every board's vectors.cpp: the initial
// stack pointer, then the 15 system exceptions (reset … SysTick) and the part's external
// interrupts. A board fills it at compile time (constinit) and places it in `.vectors`.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

namespace pvg::cortexm {

using Handler = void (*)();

inline constexpr int kSystemVectors = 15;  // after the initial SP: reset .. SysTick

template <int ExternalIrqs>
struct VectorTable {
  const void* initial_stack_pointer;
  std::array<Handler, kSystemVectors + ExternalIrqs> handlers;
};

// Every entry `fallback`, then reset (exception 1), the reserved entries (7–10, 13) empty
// and SysTick (exception 15); the board sets the rest.
template <int ExternalIrqs>
constexpr std::array<Handler, kSystemVectors + ExternalIrqs> system_handlers(Handler fallback, Handler reset,
                                                                             Handler systick) {
  std::array<Handler, kSystemVectors + ExternalIrqs> h{};
  h.fill(fallback);
  h[0] = reset;
  for (int reserved : {7, 8, 9, 10, 13}) h[static_cast<std::size_t>(reserved - 1)] = nullptr;
  h[14] = systick;
  return h;
}

}  // namespace pvg::cortexm

extern "C" {
extern std::uint32_t __main_stack_top[];  // the linker script's
void pvg_reset_handler();                 // startup.S
void pvg_fault_entry();                   // startup.S: every fault and unexpected exception
void pvg_systick_handler();               // systick_clock.cpp
}
