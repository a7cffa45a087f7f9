#include "census.hpp"

#include <bit>
#include <cmath>

extern "C" {
float __real_expf(float);
float __real_logf(float);
float __real_sinf(float);
float __real_cosf(float);
float __wrap_expf(float x);
float __wrap_logf(float x);
float __wrap_sinf(float x);
float __wrap_cosf(float x);
}

namespace {

using pvg::image_test::PathCensus;
PathCensus g_census;
bool g_on = false;

// The bounds fdlibm's single-precision functions branch on, as bit patterns of |x|.
constexpr std::uint32_t kExpTiny = 0x31800000;       // 2^-28
constexpr std::uint32_t kExpHalfLn2 = 0x3eb17218;    // ln2/2
constexpr std::uint32_t kPiOver4 = 0x3f490fd8;
constexpr std::uint32_t kThreePiOver4 = 0x4016cbe4;
constexpr std::uint32_t kMediumLimit = 0x43490f80;   // 2^7·pi/2
constexpr float kExpUnderflow = -103.972076f;        // below: 0
constexpr float kExpSubnormal = -87.3365447f;        // below: a subnormal result

std::uint32_t magnitude_bits(float x) { return std::bit_cast<std::uint32_t>(x) & 0x7fffffffu; }

void count_trig(float x) {
  const std::uint32_t m = magnitude_bits(x);
  if (m <= kPiOver4) ++g_census.trig_small;
  else if (m < kThreePiOver4) ++g_census.trig_quick;
  else if (m <= kMediumLimit) ++g_census.trig_medium;
  else ++g_census.trig_huge;
}

}  // namespace

float __wrap_expf(float x) {
  if (g_on) {
    const std::uint32_t m = magnitude_bits(x);
    if (x < kExpUnderflow) ++g_census.exp_underflow;
    else if (m < kExpTiny) ++g_census.exp_tiny;
    else if (m <= kExpHalfLn2) ++g_census.exp_unreduced;
    else if (x < kExpSubnormal) ++g_census.exp_subnormal;
    else ++g_census.exp_reduced;
  }
  return __real_expf(x);
}

float __wrap_logf(float x) {
  if (g_on) {
    if (x == 1.0f) ++g_census.log_one;
    else if (std::fpclassify(x) == FP_SUBNORMAL) ++g_census.log_subnormal;
    else ++g_census.log_normal;
  }
  return __real_logf(x);
}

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
