// "Escape" (the paper's section VI-C): in soft mode a person who leaves every guide
// sees every weight fall towards zero (eq. 15). The app reports it as an event once
// every weight has stayed below `weight` for `hold_cycles` consecutive ticks, and
// re-arms when a weight reaches `rearm_weight` again (or the mode leaves soft), so a
// hand that lingers near the threshold reports one escape, not a stream of them.
// `pvg record` and `pvg teach` start recording a new demonstration on it.
#pragma once

#include <cstdint>

#include "pvg/guide/mode.hpp"
#include "pvg/math/scalar.hpp"

namespace pvg::app {

template <typename S>
struct EscapeConfig {
  std::uint32_t hold_ms = 0;              // every weight low this long [ms]; 0: no escape events
  S weight{math::cst<S>(0.05)};           // "low": below this [–] (the paper's A.2 bar)
  S rearm_weight{math::cst<S>(0.2)};      // a weight at or above this re-arms the event [–]
};

template <typename S>
constexpr bool is_valid(const EscapeConfig<S>& c) noexcept {
  return c.hold_ms == 0 || (S(0) < c.weight && c.weight < c.rearm_weight && !(S(1) < c.rearm_weight));
}

template <typename S>
class EscapeWatch {
 public:
  // hold_cycles = 0: never reports.
  void configure(std::uint32_t hold_cycles, S weight, S rearm_weight) noexcept {
    hold_cycles_ = hold_cycles;
    weight_ = weight;
    rearm_weight_ = rearm_weight;
    reset();
  }
  void reset() noexcept {
    low_cycles_ = 0;
    armed_ = true;
  }

  // One tick's weights; true on the tick the escape is reported.
  bool escaped(GuideMode mode, const S* weights, int guides) noexcept {
    if (hold_cycles_ == 0) return false;
    if (mode != GuideMode::soft || guides == 0) {
      reset();
      return false;
    }
    bool all_low = true, any_high = false;
    for (int n = 0; n < guides; ++n) {
      all_low = all_low && weights[n] < weight_;
      any_high = any_high || !(weights[n] < rearm_weight_);
    }
    if (any_high) armed_ = true;
    low_cycles_ = all_low ? low_cycles_ + (low_cycles_ < hold_cycles_ ? 1u : 0u) : 0u;
    if (armed_ && low_cycles_ >= hold_cycles_) {
      armed_ = false;
      return true;
    }
    return false;
  }

 private:
  std::uint32_t hold_cycles_ = 0;
  std::uint32_t low_cycles_ = 0;
  S weight_{};
  S rearm_weight_{};
  bool armed_ = true;
};

}  // namespace pvg::app
