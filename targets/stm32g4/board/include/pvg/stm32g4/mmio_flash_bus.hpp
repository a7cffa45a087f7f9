// The flash interface's registers and bank 2's memory as G4Flash's bus, on the part.
#pragma once

#include <atomic>
#include <cstdint>

#include "pvg/stm32g4/registers.hpp"

namespace pvg::stm32g4 {

extern std::atomic<std::uint32_t> g_ecc_fault_address;  // set by the NMI (flash_ecc_nmi.cpp)
extern std::atomic<bool> g_ecc_fault;

struct MmioFlashBus {
  std::uint32_t reg(std::uint32_t address) noexcept { return mmio(address); }
  void set_reg(std::uint32_t address, std::uint32_t v) noexcept { mmio(address) = v; }
  std::uint32_t mem(std::uint32_t address) noexcept { return mmio(address); }
  void set_mem(std::uint32_t address, std::uint32_t v) noexcept { mmio(address) = v; }
  bool take_ecc_fault(std::uint32_t& address) noexcept {
    if (!g_ecc_fault.exchange(false, std::memory_order_acquire)) return false;
    address = g_ecc_fault_address.load(std::memory_order_relaxed);
    return true;
  }
};

}  // namespace pvg::stm32g4
