#include "tick_counter.hpp"

#include "pvg/cortexm/registers.hpp"

namespace pvg::image_test {

using namespace cortexm;

std::uint32_t tick_counter_mark() noexcept { return reg(systick::kVal); }

void TickCounter::start() noexcept {
  reg(systick::kCtrl) = 0;
  reg(systick::kLoad) = systick::kMaxReload;
  reg(systick::kVal) = 0;
  reg(systick::kCtrl) = systick::kCtrlCoreClock | systick::kCtrlEnable;
  while (reg(systick::kVal) == 0) {
  }
  // The smallest of a few empty regions: the markers' cost alone.
  overhead_counts_ = ~0u;
  for (int i = 0; i < 8; ++i) {
    const std::uint32_t b = tick_counter_mark();
    const std::uint32_t counts = (b - tick_counter_mark()) & systick::kMaxReload;
    if (counts < overhead_counts_) overhead_counts_ = counts;
  }
}

std::uint32_t TickCounter::instructions_since(std::uint32_t begin_mark) const noexcept {
  const std::uint32_t counts = (begin_mark - tick_counter_mark()) & systick::kMaxReload;
  const std::uint32_t net = counts > overhead_counts_ ? counts - overhead_counts_ : 0;
  return (net * 5u + 4u) / 8u;  // 1.6 counts per instruction, rounded
}

}  // namespace pvg::image_test
