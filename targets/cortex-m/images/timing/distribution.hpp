// Summary of per-tick instruction counts: order statistics and a coarse histogram.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <span>

#include "pvg/cortexm/console.hpp"

namespace pvg::image_test {

struct Distribution {
  std::uint32_t min = 0, median = 0, p99 = 0, p9999 = 0, max = 0;
  std::uint64_t mean = 0;
};

// Sorts `samples` in place (no heap: std::sort works in place).
inline Distribution summarise(std::span<std::uint32_t> samples) noexcept {
  Distribution d;
  if (samples.empty()) return d;
  std::sort(samples.begin(), samples.end());
  const std::size_t n = samples.size();
  // Nearest-rank percentile: the smallest sample with at least p of all at or below it.
  const auto rank = [&](std::uint64_t per_10000) {
    const std::uint64_t r = (per_10000 * n + 9999) / 10000;
    return samples[static_cast<std::size_t>(r == 0 ? 0 : r - 1)];
  };
  std::uint64_t sum = 0;
  for (std::uint32_t s : samples) sum += s;
  d.min = samples.front();
  d.max = samples.back();
  d.median = rank(5000);
  d.p99 = rank(9900);
  d.p9999 = rank(9999);
  d.mean = sum / n;
  return d;
}

// Ten equal-width bins from min to max of sorted samples, printed as "lo-hi: count".
inline void print_histogram(std::span<const std::uint32_t> sorted, cortexm::Console& out) noexcept {
  if (sorted.empty()) return;
  constexpr int kBins = 10;
  const std::uint32_t lo = sorted.front();
  const std::uint32_t width = (sorted.back() - lo) / kBins + 1;
  std::size_t i = 0;
  for (int b = 0; b < kBins && i < sorted.size(); ++b) {
    const std::uint32_t hi = lo + width * static_cast<std::uint32_t>(b + 1);
    std::size_t count = 0;
    while (i < sorted.size() && sorted[i] < hi) {
      ++count;
      ++i;
    }
    out.text("    ").udec(hi - width).text("-").udec(hi - 1).text(": ").udec(count).endl();
  }
}

}  // namespace pvg::image_test
