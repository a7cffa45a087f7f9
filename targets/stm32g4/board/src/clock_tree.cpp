#include "pvg/stm32g4/clock_tree.hpp"

#include "pvg/stm32g4/registers.hpp"

namespace pvg::stm32g4 {
namespace {

// Register reads a start-up step may wait (HSE needs up to ~2 ms at 16 MHz: ~32 000 reads).
constexpr std::uint32_t kWaitReads = 200'000;

bool wait_set(std::uint32_t address, std::uint32_t bits) noexcept {
  for (std::uint32_t i = 0; i < kWaitReads; ++i) {
    if ((mmio(address) & bits) == bits) return true;
  }
  return false;
}

void delay_cycles(std::uint32_t n) noexcept {
  for (std::uint32_t i = 0; i < n; ++i) asm volatile("nop");
}

}  // namespace

ClockSource configure_clock_tree() noexcept {
  mmio(rcc::kApb1enr1) |= rcc::kPwrEn;
  read_back(rcc::kApb1enr1);          // the enable takes effect before PWR is touched
  mmio(pwr::kCr5) &= ~pwr::kR1Mode;    // range 1 boost

  mmio(rcc::kCr) |= rcc::kHseOn;
  const bool hse = wait_set(rcc::kCr, rcc::kHseReady);
  if (!hse) mmio(rcc::kCr) &= ~rcc::kHseOn;
  mmio(rcc::kPllcfgr) = hse ? rcc::pllcfgr(rcc::PllSource::hse, 6, 85, 2, 2)      // 24 MHz / 6
                            : rcc::pllcfgr(rcc::PllSource::hsi16, 4, 85, 2, 2);  // 16 MHz / 4
  mmio(rcc::kCr) |= rcc::kPllOn;
  if (!wait_set(rcc::kCr, rcc::kPllReady)) return ClockSource::not_locked;

  mmio(flash::kAcr) = (mmio(flash::kAcr) & ~flash::kLatencyMask) | flash::kLatency170MHz | flash::kPrefetch |
                      flash::kICache | flash::kDCache;
  while ((mmio(flash::kAcr) & flash::kLatencyMask) != flash::kLatency170MHz) {
  }
  mmio(rcc::kCfgr) = (mmio(rcc::kCfgr) & ~rcc::kHpreMask) | rcc::kHpreDiv2;
  mmio(rcc::kCfgr) = (mmio(rcc::kCfgr) & ~3u) | rcc::kSwPll;
  while ((mmio(rcc::kCfgr) & (3u << 2)) != rcc::kSwsPll) {
  }
  delay_cycles(170);  // ≥ 1 µs at 85 MHz HCLK
  mmio(rcc::kCfgr) &= ~rcc::kHpreMask;

  mmio(rcc::kCcipr) = (mmio(rcc::kCcipr) & ~rcc::kFdcanSelMask) | rcc::kFdcanSelPllq;
  return hse ? ClockSource::hse : ClockSource::hsi16;
}

const char* to_string(ClockSource s) noexcept {
  switch (s) {
    case ClockSource::hse: return "HSE 24 MHz crystal, PLL 170 MHz";
    case ClockSource::hsi16: return "HSI16 (the crystal did not start), PLL 170 MHz: CAN timing off the crystal's accuracy";
    case ClockSource::not_locked: return "PLL not locked: HSI16 16 MHz";
  }
  return "?";
}

}  // namespace pvg::stm32g4
