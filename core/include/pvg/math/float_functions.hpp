// exp and log for float that the compiler can inline into the tick: a range reduction
// and a short polynomial, no table, no division in exp, one in log, and the same
// instructions for every argument in range (no slow path for subnormal results, where
// newlib's expf takes its longest one). Math<float> (scalar.hpp) uses them; double keeps
// <cmath>.
//
// Accuracy, measured over every float of the domain against the double functions
// (tests/core/float_functions_test.cpp samples it; with PVG_ULPS_STRIDE=1 it sweeps every
// float; docs/timing.md, "exp and log in the core"):
//   exp_f32  max 1 ulp, 0 for x < −103.97, +inf from 88.72 up
//   log_f32  max 1 ulp for x > 0 (subnormals too), −inf at 0, NaN below, +inf at +inf
// The polynomials' own error is below 0.04 ulp; the rest is float rounding of the steps.
#pragma once

#include <bit>
#include <cstdint>
#include <limits>

namespace pvg::math {

namespace float_detail {

inline constexpr float kLog2e = 1.44269502f;             // 1/ln 2, rounded
inline constexpr float kLn2Hi = 0.693115234375f;         // ln 2 with 12 zero low bits: k·kLn2Hi is exact
inline constexpr float kLn2Lo = 3.19461833e-05f;         // ln 2 − kLn2Hi
inline constexpr float kRoundShifter = 12582912.0f;      // 1.5·2²³: adding it rounds to an integer
inline constexpr float kExpMaxArg = 88.7228394f;         // above: exp overflows float
inline constexpr float kExpMinArg = -103.972084f;        // below: exp is under half the least subnormal

// 2^k for k in [−126, 127], built from its exponent field.
inline float pow2(std::int32_t k) noexcept {
  return std::bit_cast<float>(static_cast<std::uint32_t>(k + 127) << 23);
}

}  // namespace float_detail

// e^x. x = k·ln 2 + r with |r| ≤ ½ ln 2, e^r by a degree-6 polynomial fitted for
// relative error on that interval, times 2^k applied as two exact halves so that a
// subnormal result is rounded once, like any other.
inline float exp_f32(float x) noexcept {
  using namespace float_detail;
  if (!(x < kExpMaxArg)) return x != x ? x : std::numeric_limits<float>::infinity();
  if (x < kExpMinArg) return 0.0f;
  const float shifted = x * kLog2e + kRoundShifter;
  const float kf = shifted - kRoundShifter;  // round(x / ln 2), exactly
  const auto k = static_cast<std::int32_t>(kf);
  const float r = (x - kf * kLn2Hi) - kf * kLn2Lo;
  // e^r = 1 + r + r²·q(r)
  const float q = 0.499999881f + r * (0.166665182f + r * (0.0416695364f + r * (0.00836893637f + r * 0.0013751334f)));
  const float er = 1.0f + (r + (r * r) * q);
  const std::int32_t k_half = k / 2;  // k in [−150, 128]: both halves stay normal
  return (er * pow2(k_half)) * pow2(k - k_half);
}

// ln x. x = 2^e·m with m in [√½, √2), f = m − 1 (exact), s = f/(2 + f):
// ln m = 2 atanh s = f − s·(f − R(s²)), with R the series 2z/3 + 2z²/5 + 2z³/7 + 2z⁴/9
// (its truncation is below 10⁻⁹ of ln m), and ln x = e·ln 2 + ln m with ln 2 split.
inline float log_f32(float x) noexcept {
  using namespace float_detail;
  if (!(x > 0.0f)) return x == 0.0f ? -std::numeric_limits<float>::infinity() : std::numeric_limits<float>::quiet_NaN();
  if (x == std::numeric_limits<float>::infinity()) return x;
  std::int32_t e_bias = 0;
  if (x < std::numeric_limits<float>::min()) {  // subnormal: scale into the normal range
    x *= 8388608.0f;                             // 2²³
    e_bias = -23;
  }
  // Shifting the bits by those of √½ puts m's exponent field at 0 for m in [√½, √2).
  constexpr std::int32_t kSqrtHalfBits = 0x3f3504f3;
  const std::int32_t offset = std::bit_cast<std::int32_t>(x) - kSqrtHalfBits;
  const std::int32_t e = (offset >> 23) + e_bias;  // arithmetic shift: floor
  const float m = std::bit_cast<float>((offset & 0x007fffff) + kSqrtHalfBits);
  const float f = m - 1.0f;
  const float s = f / (2.0f + f);
  const float z = s * s;
  const float big_r = z * (0.666666687f + z * (0.400000006f + z * (0.285714298f + z * 0.222222224f)));
  const float log_m = f - s * (f - big_r);
  const auto ef = static_cast<float>(e);
  return ef * kLn2Hi + (log_m + ef * kLn2Lo);
}

}  // namespace pvg::math
