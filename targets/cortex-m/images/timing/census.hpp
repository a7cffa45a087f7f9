// Which path newlib's sinf and cosf take, call by call. Only in the census image
// (pvg_timing_census), which is linked with --wrap for sinf and cosf so that every call
// from the core passes through census.cpp first.
#pragma once

#include <cstdint>

namespace pvg::image_test {

struct PathCensus {
  // sinf + cosf, by argument reduction. (exp and log are the core's own, float_functions.hpp:
  // inlined, one path for every argument in range, so there is no path to count.)
  std::uint32_t trig_small = 0;   // |x| <= pi/4: no reduction
  std::uint32_t trig_quick = 0;   // |x| < 3pi/4: one step
  std::uint32_t trig_medium = 0;  // |x| <= 2^7 pi/2: Cody-Waite
  std::uint32_t trig_huge = 0;    // larger: Payne-Hanek
};

// Starts counting from zero / stops and returns what was counted.
void census_start() noexcept;
PathCensus census_stop() noexcept;

}  // namespace pvg::image_test
