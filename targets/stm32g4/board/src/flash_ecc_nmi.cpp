// The NMI: on this part the flash raises it for a double ECC error (ECCD, RM0440 5.3.9)
// when a read hits a double word a power cut left inconsistent. The handler records it
// and clears the flag; the bank-2 driver's read() then answers hardware_fault and the
// image slots treat the slot as unreadable. Any other NMI is a fault.
#include <atomic>
#include <cstdint>

#include "pvg/stm32g4/mmio_flash_bus.hpp"
#include "pvg/stm32g4/registers.hpp"

namespace pvg::stm32g4 {

std::atomic<std::uint32_t> g_ecc_fault_address{0};
std::atomic<bool> g_ecc_fault{false};

}  // namespace pvg::stm32g4

extern "C" void pvg_fault_entry();

extern "C" void pvg_nmi_handler() {
  using namespace pvg::stm32g4;
  const std::uint32_t eccr = mmio(flash::kEccr);
  if ((eccr & flash::kEccDetected) == 0) {
    pvg_fault_entry();  // not the flash: reported like any fault
    return;
  }
  g_ecc_fault_address.store(eccr & 0x7FFFFu, std::memory_order_relaxed);
  g_ecc_fault.store(true, std::memory_order_release);
  mmio(flash::kEccr) = eccr;  // ECCD is cleared by writing 1
}
