#include "census.hpp"

#include <bit>

extern "C" {
float __real_sinf(float);
float __real_cosf(float);
float __wrap_sinf(float x);
float __wrap_cosf(float x);
}

namespace {

using pvg::image_test::PathCensus;
PathCensus g_census;
bool g_on = false;

// The bounds fdlibm's single-precision sinf/cosf branch on, as bit patterns of |x|.
constexpr std::uint32_t kPiOver4 = 0x3f490fd8;
constexpr std::uint32_t kThreePiOver4 = 0x4016cbe4;
constexpr std::uint32_t kMediumLimit = 0x43490f80;   // 2^7·pi/2

std::uint32_t magnitude_bits(float x) { return std::bit_cast<std::uint32_t>(x) & 0x7fffffffu; }

void count_trig(float x) {
  const std::uint32_t m = magnitude_bits(x);
  if (m <= kPiOver4) ++g_census.trig_small;
  else if (m < kThreePiOver4) ++g_census.trig_quick;
  else if (m <= kMediumLimit) ++g_census.trig_medium;
  else ++g_census.trig_huge;
}

}  // namespace

float __wrap_sinf(float x) {
  if (g_on) count_trig(x);
  return __real_sinf(x);
}

float __wrap_cosf(float x) {
  if (g_on) count_trig(x);
  return __real_cosf(x);
}

namespace pvg::image_test {

void census_start() noexcept {
  g_census = PathCensus{};
  g_on = true;
}

PathCensus census_stop() noexcept {
  g_on = false;
  return g_census;
}

}  // namespace pvg::image_test
