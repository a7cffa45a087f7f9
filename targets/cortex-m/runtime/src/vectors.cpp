// The vector table at address 0: initial stack pointer, reset, and every exception
// routed to the fault report except SysTick (the clock). No peripheral interrupt is
// enabled, so any IRQ that arrives is reported as unexpected.
#include "pvg/cortexm/vector_table.hpp"

inline constexpr int kExternalIrqs = 32;  // MPS2 AN385/AN386
using Table = pvg::cortexm::VectorTable<kExternalIrqs>;

extern "C" const Table pvg_vector_table;  // named so the link can ask for it

__attribute__((section(".vectors"), used)) constinit const Table pvg_vector_table = {
    __main_stack_top,
    pvg::cortexm::system_handlers<kExternalIrqs>(pvg_fault_entry, pvg_reset_handler, pvg_systick_handler)};
