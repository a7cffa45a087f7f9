// The STM32G474's vector table at the start of flash (RM0440 table 97: 16 system
// exceptions and 102 interrupt lines). Reset, NMI (flash ECC), the faults, SysTick and
// FDCAN1's interrupt line 0 have handlers; any other interrupt is unexpected and reported
// as a fault.
#include "pvg/cortexm/vector_table.hpp"
#include "pvg/stm32g4/registers.hpp"

inline constexpr int kExternalIrqs = 102;
using Table = pvg::cortexm::VectorTable<kExternalIrqs>;

extern "C" {
void pvg_nmi_handler();         // flash_ecc_nmi.cpp
void pvg_fdcan1_it0_handler();  // the image's (app_main.cpp)
extern const Table pvg_vector_table;
}

namespace {

constexpr auto make_handlers() {
  auto h = pvg::cortexm::system_handlers<kExternalIrqs>(pvg_fault_entry, pvg_reset_handler, pvg_systick_handler);
  h[1] = pvg_nmi_handler;  // exception 2
  h[static_cast<std::size_t>(pvg::cortexm::kSystemVectors + pvg::stm32g4::kIrqFdcan1It0)] = pvg_fdcan1_it0_handler;
  return h;
}

}  // namespace

__attribute__((section(".vectors"), used)) constinit const Table pvg_vector_table = {__main_stack_top, make_handlers()};
