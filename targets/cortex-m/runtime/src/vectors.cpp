// The vector table at address 0: initial stack pointer, reset, and every exception
// routed to the fault report except SysTick (the clock). No peripheral interrupt is
// enabled, so any IRQ that arrives is reported as unexpected.
#include <array>
#include <cstdint>

using Handler = void (*)();

inline constexpr int kSystemVectors = 15;  // after the initial SP: reset .. SysTick
inline constexpr int kExternalIrqs = 32;   // MPS2 AN385/AN386

struct VectorTable {
  const void* initial_stack_pointer;
  std::array<Handler, kSystemVectors + kExternalIrqs> handlers;
};

extern "C" {
extern std::uint32_t __main_stack_top[];
void pvg_reset_handler();
void pvg_fault_entry();
void pvg_systick_handler();
extern const VectorTable pvg_vector_table;  // named so the link can ask for it
}

namespace {

constexpr std::array<Handler, kSystemVectors + kExternalIrqs> make_handlers() {
  std::array<Handler, kSystemVectors + kExternalIrqs> h{};
  h.fill(pvg_fault_entry);
  h[0] = pvg_reset_handler;  // exception 1
  for (int reserved : {7, 8, 9, 10, 13}) h[static_cast<std::size_t>(reserved - 1)] = nullptr;
  h[14] = pvg_systick_handler;  // exception 15
  return h;
}

}  // namespace

__attribute__((section(".vectors"), used)) constinit const VectorTable pvg_vector_table = {
    __main_stack_top, make_handlers()};
