// The STM32G474's vector table at the start of flash (RM0440 table 97: 16 system
// exceptions and 102 interrupt lines). Reset, NMI (flash ECC), the faults, SysTick and
// FDCAN1's interrupt line 0 have handlers; any other interrupt is unexpected and reported
// as a fault.
#include <array>
#include <cstdint>

#include "pvg/stm32g4/registers.hpp"

using Handler = void (*)();

inline constexpr int kSystemVectors = 15;  // after the initial SP: reset .. SysTick
inline constexpr int kExternalIrqs = 102;

struct VectorTable {
  const void* initial_stack_pointer;
  std::array<Handler, kSystemVectors + kExternalIrqs> handlers;
};

extern "C" {
extern std::uint32_t __main_stack_top[];
void pvg_reset_handler();
void pvg_fault_entry();
void pvg_systick_handler();
void pvg_nmi_handler();
void pvg_fdcan1_it0_handler();  // the image's (app_main.cpp)
extern const VectorTable pvg_vector_table;
}

namespace {

constexpr std::array<Handler, kSystemVectors + kExternalIrqs> make_handlers() {
  std::array<Handler, kSystemVectors + kExternalIrqs> h{};
  h.fill(pvg_fault_entry);
  h[0] = pvg_reset_handler;  // exception 1
  h[1] = pvg_nmi_handler;    // exception 2
  for (int reserved : {7, 8, 9, 10, 13}) h[static_cast<std::size_t>(reserved - 1)] = nullptr;
  h[14] = pvg_systick_handler;  // exception 15
  h[static_cast<std::size_t>(kSystemVectors + pvg::stm32g4::kIrqFdcan1It0)] = pvg_fdcan1_it0_handler;
  return h;
}

}  // namespace

__attribute__((section(".vectors"), used)) constinit const VectorTable pvg_vector_table = {
    __main_stack_top, make_handlers()};
