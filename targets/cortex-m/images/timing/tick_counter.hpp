// Counts the instructions of one region of code under QEMU's -icount shift=6: every
// instruction then takes 64 ns of virtual time, and SysTick on the 25 MHz core clock
// advances 1.6 counts per instruction (checked by the bring-up image). The counter is
// read by two marker functions that the compiler may neither inline nor move code
// across (noipa); the markers' own cost is measured once and subtracted. SysTick's
// interrupt is off while counting, and a region must stay below 2^24 counts (~10⁷
// instructions); the difference is taken modulo 2^24, so one wrap inside is harmless.
#pragma once

#include <cstdint>

namespace pvg::image_test {

__attribute__((noipa)) std::uint32_t tick_counter_mark() noexcept;

class TickCounter {
 public:
  // Stops the SysTick interrupt, runs the counter free, measures the markers' cost.
  void start() noexcept;
  std::uint32_t begin() const noexcept { return tick_counter_mark(); }
  // Instructions since `begin_mark`, markers excluded.
  std::uint32_t instructions_since(std::uint32_t begin_mark) const noexcept;
  std::uint32_t marker_overhead_counts() const noexcept { return overhead_counts_; }

 private:
  std::uint32_t overhead_counts_ = 0;
};

}  // namespace pvg::image_test
