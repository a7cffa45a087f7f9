// exp, log and sin/cos for float that the compiler can inline into the tick: a range
// reduction and a short polynomial, no table, no division in exp, one in log, and the
// same instructions for every argument in range (no slow path for subnormal results, where
// newlib's expf takes its longest one). Math<float> (scalar.hpp) uses them; double keeps
// <cmath>.
//
// Accuracy, measured over every float of the domain against the double functions
// (tests/core/float_functions_test.cpp samples it; with PVG_ULPS_STRIDE=1 it sweeps every
// float; docs/timing.md, "exp and log in the core"):
//   exp_f32  max 1 ulp, 0 for x < −103.97, +inf from 88.72 up
//   exp_nonpositive_f32  exp_f32's value for every x ≤ 0
//   sincos_f32  max 2 ulp for |x| ≤ 64 (sin(−0) gives +0)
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

// e^x for x ≤ 0, the arguments the tick has (a log-weight minus the largest, −½d²): the
// same value as exp_f32(x), bit for bit, in fewer instructions. With k ≤ 0 no overflow
// check is needed, and 2^k is applied as one exponent shift by k + 64 (exact: the result
// stays normal for k ≥ −150) and one multiply by 2^−64, which rounds a subnormal result
// once, as exp_f32's two halves do. k is read from `shifted`'s low bits (1.5·2²³ + k)
// instead of by a conversion. NaN stays NaN, x < −103.97 gives 0; x > 0 is outside its
// domain (exp_f32 takes it).
inline float exp_nonpositive_f32(float x) noexcept {
  using namespace float_detail;
  if (!(x >= kExpMinArg)) return x != x ? x : 0.0f;
  const float shifted = x * kLog2e + kRoundShifter;
  const float kf = shifted - kRoundShifter;  // round(x / ln 2) in [−150, 0], exactly
  const float r = (x - kf * kLn2Hi) - kf * kLn2Lo;
  const float q = 0.499999881f + r * (0.166665182f + r * (0.0416695364f + r * (0.00836893637f + r * 0.0013751334f)));
  const float er = 1.0f + (r + (r * r) * q);
  // shifted's bits are 0x4B400000 + k: shifted left by 23, the constant's bits leave and
  // k·2²³ (mod 2³²) stays, the exponent-field step for 2^k.
  const std::uint32_t k_field = std::bit_cast<std::uint32_t>(shifted) << 23;
  constexpr std::uint32_t kBiasField = 64u << 23;
  constexpr float kTwoPowMinus64 = 5.42101086e-20f;  // 2^−64, exact
  return std::bit_cast<float>(std::bit_cast<std::uint32_t>(er) + k_field + kBiasField) * kTwoPowMinus64;
}

// Two exp_nonpositive_f32 at once, each the same value as alone: the two evaluations'
// steps interleaved, so that an in-order FPU always has an independent operation to
// issue (on the Cortex-M4 an FP result used by the next instruction costs a cycle more,
// and the polynomial alone is one dependent chain). Out of range, each goes alone.
inline void exp_nonpositive_f32x2(float x0, float x1, float& y0, float& y1) noexcept {
  using namespace float_detail;
  if (!(x0 >= kExpMinArg) || !(x1 >= kExpMinArg)) {
    y0 = exp_nonpositive_f32(x0);
    y1 = exp_nonpositive_f32(x1);
    return;
  }
  const float shifted0 = x0 * kLog2e + kRoundShifter;
  const float shifted1 = x1 * kLog2e + kRoundShifter;
  const float kf0 = shifted0 - kRoundShifter;
  const float kf1 = shifted1 - kRoundShifter;
  const float r0 = (x0 - kf0 * kLn2Hi) - kf0 * kLn2Lo;
  const float r1 = (x1 - kf1 * kLn2Hi) - kf1 * kLn2Lo;
  const float q0 = 0.499999881f + r0 * (0.166665182f + r0 * (0.0416695364f + r0 * (0.00836893637f + r0 * 0.0013751334f)));
  const float q1 = 0.499999881f + r1 * (0.166665182f + r1 * (0.0416695364f + r1 * (0.00836893637f + r1 * 0.0013751334f)));
  const float er0 = 1.0f + (r0 + (r0 * r0) * q0);
  const float er1 = 1.0f + (r1 + (r1 * r1) * q1);
  constexpr std::uint32_t kBiasField = 64u << 23;
  constexpr float kTwoPowMinus64 = 5.42101086e-20f;
  y0 = std::bit_cast<float>(std::bit_cast<std::uint32_t>(er0) + (std::bit_cast<std::uint32_t>(shifted0) << 23) + kBiasField) *
       kTwoPowMinus64;
  y1 = std::bit_cast<float>(std::bit_cast<std::uint32_t>(er1) + (std::bit_cast<std::uint32_t>(shifted1) << 23) + kBiasField) *
       kTwoPowMinus64;
}

// sin x and cos x together, for |x| ≤ 64 (math/angle.hpp's pass-through bound; it
// reduces every other angle into [−π, π] first). x = n·π/2 + r with n = nearest(2x/π) by
// the 1.5·2²³ rounding trick and π/2 in four parts (the first three 17 bits wide, so that
// n·part is exact for |n| < 2⁷), |r| ≤ π/4; sin r and cos r by their Taylor polynomials to
// r⁹ and r¹⁰ (truncation below 2·10⁻⁹ of the result), evaluated side by side; n's two low
// bits, from `shifted`'s, swap the pair and set their signs. No table, no division, no
// branch: the same instructions for every x.
inline void sincos_f32(float x, float& sin_x, float& cos_x) noexcept {
  using namespace float_detail;
  constexpr float kTwoOverPi = 0.636619747f;
  constexpr float kPio2Part1 = 1.57078552e+00f;   // π/2's first 17 bits (0x3fc90f80)
  constexpr float kPio2Part2 = 1.08042732e-05f;   // the next 17 (0x37354400)
  constexpr float kPio2Part3 = 6.07709438e-11f;   // the next 17 (0x2e85a300)
  constexpr float kPio2Part4 = 6.12323426e-17f;   // the rest, rounded (0x248d3132)
  const float shifted = x * kTwoOverPi + kRoundShifter;
  const float nf = shifted - kRoundShifter;  // n, exactly
  const float r = (((x - nf * kPio2Part1) - nf * kPio2Part2) - nf * kPio2Part3) - nf * kPio2Part4;
  const float z = r * r;
  const float sin_r = r + (r * z) * (-0.166666672f + z * (0.00833333377f + z * (-0.000198412701f + z * 2.75573143e-06f)));
  const float cos_r =
      1.0f + z * (-0.5f + z * (0.0416666679f + z * (-0.00138888892f + z * (2.48015876e-05f + z * -2.75573189e-07f))));
  // shifted's bits are 0x4B400000 + n: their two low bits are n mod 4 (the quadrant).
  const std::uint32_t quadrant = std::bit_cast<std::uint32_t>(shifted);
  const bool odd = (quadrant & 1u) != 0;
  const float s = odd ? cos_r : sin_r;  // quadrants 1 and 3 swap sin and cos
  const float c = odd ? sin_r : cos_r;
  sin_x = std::bit_cast<float>(std::bit_cast<std::uint32_t>(s) ^ ((quadrant & 2u) << 30));         // − in 2, 3
  cos_x = std::bit_cast<float>(std::bit_cast<std::uint32_t>(c) ^ (((quadrant + 1u) & 2u) << 30));  // − in 1, 2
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

// Two log_f32 at once, each the same value as alone: for two normal finite x their steps
// interleaved (as exp_nonpositive_f32x2, for an in-order FPU); else each goes alone.
inline void log_f32x2(float x0, float x1, float& y0, float& y1) noexcept {
  using namespace float_detail;
  constexpr float kMinNormal = std::numeric_limits<float>::min();
  constexpr float kInf = std::numeric_limits<float>::infinity();
  if (!(x0 >= kMinNormal && x0 < kInf) || !(x1 >= kMinNormal && x1 < kInf)) {
    y0 = log_f32(x0);
    y1 = log_f32(x1);
    return;
  }
  constexpr std::int32_t kSqrtHalfBits = 0x3f3504f3;
  const std::int32_t offset0 = std::bit_cast<std::int32_t>(x0) - kSqrtHalfBits;
  const std::int32_t offset1 = std::bit_cast<std::int32_t>(x1) - kSqrtHalfBits;
  const float m0 = std::bit_cast<float>((offset0 & 0x007fffff) + kSqrtHalfBits);
  const float m1 = std::bit_cast<float>((offset1 & 0x007fffff) + kSqrtHalfBits);
  const float f0 = m0 - 1.0f;
  const float f1 = m1 - 1.0f;
  const float s0 = f0 / (2.0f + f0);
  const float s1 = f1 / (2.0f + f1);
  const float z0 = s0 * s0;
  const float z1 = s1 * s1;
  const float big_r0 = z0 * (0.666666687f + z0 * (0.400000006f + z0 * (0.285714298f + z0 * 0.222222224f)));
  const float big_r1 = z1 * (0.666666687f + z1 * (0.400000006f + z1 * (0.285714298f + z1 * 0.222222224f)));
  const float log_m0 = f0 - s0 * (f0 - big_r0);
  const float log_m1 = f1 - s1 * (f1 - big_r1);
  const auto ef0 = static_cast<float>(offset0 >> 23);
  const auto ef1 = static_cast<float>(offset1 >> 23);
  y0 = ef0 * kLn2Hi + (log_m0 + ef0 * kLn2Lo);
  y1 = ef1 * kLn2Hi + (log_m1 + ef1 * kLn2Lo);
}

}  // namespace pvg::math
