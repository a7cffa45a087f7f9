// What the breakdowns (breakdown.cpp, stages.cpp) share: a stage's running total, the
// number of states they average over, and a way to keep a result alive.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <initializer_list>

#include "pvg/cortexm/console.hpp"
#include "pvg/math/linalg.hpp"

namespace pvg::image_test {

inline constexpr int kBreakdownStates = 100;  // averaged over the scenario's first states

struct Stage {
  const char* name;
  std::uint64_t total = 0;
};

// Keeps a result alive without letting the compiler see through it.
template <typename T>
void keep(const T& value) noexcept {
  asm volatile("" ::"r"(&value) : "memory");
}

// Σ w_n F_n as the tick sums it: a guide of weight zero adds nothing.
template <typename S, std::size_t G, typename Step>
Vec3<S> weighted_force(const std::array<S, G>& w, const std::array<Step, G>& steps, int guides) noexcept {
  Vec3<S> force = Vec3<S>::Zero();
  for (int n = 0; n < guides; ++n) {
    const auto i = static_cast<std::size_t>(n);
    if (w[i] == S(0)) continue;
    force += w[i] * steps[i].force_n;
  }
  return force;
}

// One line per stage (mean instructions per tick), their sum, and the whole tick.
inline void print_stage_table(std::initializer_list<const Stage*> stages, const Stage& whole, int states) noexcept {
  auto& c = cortexm::console();
  std::uint64_t sum = 0;
  for (const Stage* s : stages) {
    c.text("  ").udec(s->total / static_cast<std::uint64_t>(states)).text("  ").text(s->name).endl();
    sum += s->total;
  }
  c.text("  ").udec(sum / static_cast<std::uint64_t>(states)).text("  sum of the stages").endl();
  c.text("  ").udec(whole.total / static_cast<std::uint64_t>(states)).text("  ").text(whole.name).endl();
}

}  // namespace pvg::image_test
