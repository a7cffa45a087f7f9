// Which path newlib's elementary functions take, call by call. Only in the census image
// (pvg_timing_census), which is linked with --wrap for expf, logf, sinf and cosf so that
// every call from the core passes through census.cpp first.
#pragma once

#include <cstdint>

namespace pvg::image_test {

struct PathCensus {
  // expf, by the branches of newlib's (fdlibm) __ieee754_expf
  std::uint32_t exp_tiny = 0;          // |x| < 2^-28: returns 1 + x
  std::uint32_t exp_unreduced = 0;     // |x| <= ln2/2
  std::uint32_t exp_reduced = 0;       // reduced argument, normal result
  std::uint32_t exp_subnormal = 0;     // reduced argument, subnormal result (the slowest)
  std::uint32_t exp_underflow = 0;     // x < -103.97: 0 at once
  // logf
  std::uint32_t log_one = 0, log_normal = 0, log_subnormal = 0;
  // sinf + cosf, by argument reduction
  std::uint32_t trig_small = 0;   // |x| <= pi/4: no reduction
  std::uint32_t trig_quick = 0;   // |x| < 3pi/4: one step
  std::uint32_t trig_medium = 0;  // |x| <= 2^7 pi/2: Cody-Waite
  std::uint32_t trig_huge = 0;    // larger: Payne-Hanek

  std::uint32_t exp_calls() const noexcept {
    return exp_tiny + exp_unreduced + exp_reduced + exp_subnormal + exp_underflow;
  }
  std::uint32_t exp_fast() const noexcept { return exp_tiny + exp_unreduced + exp_underflow; }
};

// Starts counting from zero / stops and returns what was counted.
void census_start() noexcept;
PathCensus census_stop() noexcept;

}  // namespace pvg::image_test
