// The NUCLEO-G474RE's HAL: which class implements which interface.
//   clock     Tim2Clock: TIM2, 32 bits at 1 MHz, widened to 64 bits in software
//   CAN       FdcanPort over FDCAN1's registers (PA11 RX, PA12 TX, AF9), IRQ 21
//   flash     G4Flash: bank 2 of the dual-bank flash, 2 KiB pages (A/B image slots)
//   watchdog  IwdgWatchdog: the independent watchdog on the 32 kHz LSI
//   log       UsartLog: USART2 on PA2/PA3 (AF7), the ST-LINK virtual COM port, 115 200 8N1
#pragma once

#include <atomic>
#include <cstdint>
#include <string_view>

#include "pvg/hal/clock.hpp"
#include "pvg/hal/log.hpp"
#include "pvg/hal/watchdog.hpp"
#include "pvg/stm32g4/fdcan_port.hpp"
#include "pvg/stm32g4/registers.hpp"

namespace pvg::stm32g4 {

// GPIO pins to their alternate functions, USART2 at 115 200 baud (PCLK1 170 MHz), TIM2 at
// 1 MHz, FDCAN1's clock and pins, and the DWT cycle counter.
void configure_peripherals() noexcept;

class Tim2Clock final : public hal::Clock {
 public:
  // Called at least once per 71 minutes (2^32 µs) for the widening to hold: the app
  // polls it every control cycle.
  hal::Micros now_us() noexcept override {
    const std::uint32_t now = mmio(tim2::kCnt);
    if (now < last_) high_ += std::uint64_t{1} << 32;
    last_ = now;
    return high_ | now;
  }

 private:
  std::uint32_t last_ = 0;
  std::uint64_t high_ = 0;
};

// The independent watchdog. Once started it cannot be stopped (RM0440 41.3): a reset
// ends it. Prescaler /32 → 1 ms per count; the reload register holds up to 4095 ms.
class IwdgWatchdog final : public hal::Watchdog {
 public:
  void start(std::uint32_t timeout_us) noexcept override;
  void kick() noexcept override { mmio(iwdg::kKr) = iwdg::kReload; }
};

// A log that never blocks: lines go into a ring buffer that drain() moves to USART2 a
// byte at a time whenever its data register is empty (called from the app's idle time).
// What does not fit is dropped, and the drop is counted and reported on the next line.
class UsartLog final : public hal::Log {
 public:
  void write(hal::LogLevel level, std::string_view message) noexcept override;
  void drain() noexcept;
  std::uint32_t dropped_bytes() const noexcept { return dropped_; }

 private:
  void put(char c) noexcept;
  static constexpr std::uint32_t kCapacity = 1024;  // a power of two
  char ring_[kCapacity]{};
  std::uint32_t head_ = 0, tail_ = 0, dropped_ = 0;
};

// FDCAN1's registers and message RAM as the FdcanPort's bus.
struct Fdcan1Bus {
  static constexpr std::uint32_t kRam = fdcan::kMessageRamBase;  // FDCAN1's 848 bytes
  std::uint32_t read(fdcan::Reg r) noexcept { return mmio(fdcan::kFdcan1Base + static_cast<std::uint32_t>(r)); }
  void write(fdcan::Reg r, std::uint32_t v) noexcept { mmio(fdcan::kFdcan1Base + static_cast<std::uint32_t>(r)) = v; }
  std::uint32_t ram_read(std::uint32_t offset) noexcept { return mmio(kRam + offset); }
  void ram_write(std::uint32_t offset, std::uint32_t v) noexcept { mmio(kRam + offset) = v; }
};

inline std::uint32_t cycle_count() noexcept { return mmio(dwt::kCyccnt); }

}  // namespace pvg::stm32g4
