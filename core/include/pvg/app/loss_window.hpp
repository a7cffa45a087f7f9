// Intermittent feedback loss: latch when more than `max_missing` of the last
// `window_cycles` running cycles missed feedback. The consecutive-loss reaction
// (fault_reaction.hpp: hold, ramp, latch) resets at every good cycle, so a drive that
// drops 20 of every 21 cycles never trips it; the window does. A bit per cycle, in a ring.
#pragma once

#include <array>
#include <cstdint>

namespace pvg::app {

inline constexpr int kMaxLossWindowCycles = 256;

struct LossWindowConfig {
  // 0 and 0: derived from the consecutive-loss latch L (cycles): max_missing = L − 1, so
  // that an outage shorter than the latch never trips it, and window_cycles = 10 L (at most
  // kMaxLossWindowCycles): at 1 kHz, more than 20 missing in 210.
  int window_cycles = 0;
  int max_missing = 0;
};

// The window in force: `c` itself when given, else derived from the latch cycle count.
constexpr LossWindowConfig effective_loss_window(const LossWindowConfig& c, int latch_cycle) noexcept {
  if (c.window_cycles != 0 || c.max_missing != 0) return c;
  const int l = latch_cycle < 2 ? 2 : latch_cycle;
  const int window = 10 * l < kMaxLossWindowCycles ? 10 * l : kMaxLossWindowCycles;
  return {window, l - 1 < window ? l - 1 : window - 1};
}

// A window the app can run: 1 ≤ max_missing < window_cycles ≤ kMaxLossWindowCycles.
constexpr bool is_valid(const LossWindowConfig& c) noexcept {
  return c.window_cycles >= 2 && c.window_cycles <= kMaxLossWindowCycles && c.max_missing >= 1 &&
         c.max_missing < c.window_cycles;
}

class LossWindow {
 public:
  void configure(const LossWindowConfig& c) noexcept {
    config_ = c;
    reset();
  }
  void reset() noexcept {
    bits_.fill(0);
    next_ = 0;
    missing_ = 0;
  }
  // One running cycle; true when the missing ones in the window now exceed the limit.
  bool add(bool missing) noexcept {
    const int word = next_ / 32, bit = next_ % 32;
    const std::uint32_t mask = std::uint32_t{1} << bit;
    if ((bits_[static_cast<std::size_t>(word)] & mask) != 0) --missing_;  // the oldest cycle leaves
    if (missing) {
      bits_[static_cast<std::size_t>(word)] |= mask;
      ++missing_;
    } else {
      bits_[static_cast<std::size_t>(word)] &= ~mask;
    }
    next_ = next_ + 1 == config_.window_cycles ? 0 : next_ + 1;
    return missing_ > config_.max_missing;
  }
  int missing() const noexcept { return missing_; }

 private:
  LossWindowConfig config_{2, 1};
  std::array<std::uint32_t, kMaxLossWindowCycles / 32> bits_{};
  int next_ = 0;
  int missing_ = 0;
};

}  // namespace pvg::app
