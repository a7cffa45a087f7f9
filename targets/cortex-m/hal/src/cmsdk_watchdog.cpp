#include "pvg/cortexm/cmsdk_watchdog.hpp"

namespace pvg::cortexm {

namespace {
// CMSDK APB watchdog registers (Arm DDI 0479, Cortex-M System Design Kit TRM).
constexpr std::uintptr_t kBase = 0x40008000u;
volatile std::uint32_t& reg(std::uintptr_t offset) noexcept {
  return *reinterpret_cast<volatile std::uint32_t*>(kBase + offset);
}
constexpr std::uintptr_t kLoad = 0x000, kValue = 0x004, kControl = 0x008, kIntClear = 0x00C, kLock = 0xC00;
constexpr std::uint32_t kUnlock = 0x1ACCE551u;
constexpr std::uint32_t kIntEnable = 1u << 0, kResetEnable = 1u << 1;
}  // namespace

void CmsdkWatchdog::start(std::uint32_t timeout_us) noexcept {
  const std::uint64_t clocks = std::uint64_t{timeout_us} * (clock_hz_ / 1'000'000u);
  reg(kLock) = kUnlock;
  reg(kLoad) = clocks > 0xFFFFFFFFu ? 0xFFFFFFFFu : static_cast<std::uint32_t>(clocks);
  reg(kControl) = kIntEnable | kResetEnable;
  reg(kLock) = 0;  // any other value locks it again
  started_ = true;
}

void CmsdkWatchdog::kick() noexcept {
  if (!started_) return;
  reg(kLock) = kUnlock;
  reg(kIntClear) = 1;  // clears the interrupt and reloads the counter from LOAD
  reg(kLock) = 0;
  ++kicks_;
}

void CmsdkWatchdog::stop() noexcept {
  reg(kLock) = kUnlock;
  reg(kControl) = 0;
  reg(kIntClear) = 1;
  reg(kLock) = 0;
  started_ = false;
}

std::uint32_t CmsdkWatchdog::counter() const noexcept { return reg(kValue); }

}  // namespace pvg::cortexm
