// Integer cores of the fixed-point elementary functions. Each works on raw integers in a
// stated format, runs a fixed number of steps (no loop whose count depends on the data
// beyond a constant bound), and uses one table of at most 1 KiB (fixed_tables.hpp).
//
// Error bounds (LSB = one unit of the stated output format; measured maxima over dense
// grids are in docs/fixed-point.md, asserted by tests/fixed/fixed_functions_test.cpp):
//   exp_q30      x ∈ [−∞, 0]           |err| ≤ 2 LSB of Q.30 (2^−29 absolute)
//   log_q32      x ∈ (0, 2^31)·2^−F   |err| ≤ 4 LSB of Q.32 (1e−9 absolute)
//   isqrt        n < 2^62              exact: round(√n), no ties possible
//   reciprocal   x ≠ 0                 exact: round(2^2F / x), ties away from zero
//   reciprocal_u64, divide_by          relative error < 2^−27 (normalised, like a float)
//   sincos_q30   any angle             |err| ≤ 2 LSB of Q.30 (+ 4e−10 · |angle|/turn
//                                       from the angle-to-turn constant)
#pragma once

#include <cstdint>

#include "pvg/math/fixed.hpp"
#include "pvg/math/fixed_tables.hpp"

namespace pvg::fixed_fn {

namespace detail {
constexpr std::uint64_t mul_round(std::uint64_t a, std::uint64_t b, int shift) noexcept {
  // a·b < 2^64 by the callers' ranges; rounding to nearest.
  return (a * b + (std::uint64_t{1} << (shift - 1))) >> shift;
}
constexpr int leading_zeros(std::uint32_t v) noexcept {  // v ≠ 0; one CLZ instruction on ARMv7-M
  return __builtin_clz(v);
}
}  // namespace detail

// exp(x) for x ≤ 0 given in Q.32; result in Q.30, within [0, 2^30].
// Outside the domain (x > 0) it returns exp(0) = 2^30: callers pass x − max ≤ 0.
// x = −(n + j/128 + δ): a = exp(−n)·exp(−j/128) from two tables (one multiply), then
// exp(−δ) = 1 − q with q = δ − δ²/2 + δ³/6 (δ < 1/128, truncation < δ⁴/24 < 1.6e−10),
// applied as a − a·q (one multiply). Every step is a 32×32 → 64 multiply whose high word
// is kept (UMULL on ARMv7-M): no 64×64 product.
inline std::int32_t exp_q30(std::int64_t x_q32) noexcept {
  if (x_q32 >= 0) return std::int32_t{1} << 30;
  const std::uint64_t m = 0 - static_cast<std::uint64_t>(x_q32);
  const std::uint64_t n = m >> 32;
  if (n >= static_cast<std::uint64_t>(fixed_tables::kExpIntCount)) return 0;
  const auto f = static_cast<std::uint32_t>(m);
  const std::uint32_t j = f >> 25;
  const std::uint32_t d = f & ((std::uint32_t{1} << 25) - 1);  // δ in Q.32, < 2^25
  const auto high = [](std::uint32_t a, std::uint32_t b, std::uint32_t round) {
    return static_cast<std::uint32_t>((static_cast<std::uint64_t>(a) * b + round) >> 32);
  };
  constexpr std::uint32_t kSixthQ32 = 715827883;  // 2^32 / 6
  const std::uint32_t d2 = high(d, d, 1u << 31);       // δ², Q.32, < 2^18
  const std::uint32_t d3_6 = high(high(d2, d, 0), kSixthQ32, 1u << 31);  // δ³/6, Q.32, < 2^9
  const std::uint32_t q = d - (d2 >> 1) + d3_6;        // 1 − exp(−δ), Q.32, < 2^25
  // a ≤ 2^31 (Q.31): exp(−n)·exp(−j/128), rounded.
  const auto a = static_cast<std::uint32_t>(
      (static_cast<std::uint64_t>(fixed_tables::kExpIntQ31[static_cast<std::size_t>(n)]) *
           fixed_tables::kExpFracQ31[j] + (std::uint64_t{1} << 30)) >> 31);
  const std::uint32_t r = a - high(a, q, 1u << 31);  // a·exp(−δ), Q.31
  return static_cast<std::int32_t>((r + 1) >> 1);  // Q.31 → Q.30, rounded
}

// log(x_raw · 2^−frac_bits) for x_raw > 0, in Q.32.
// x = 2^e · m, m = (1 + j/128)(1 + t), t < 1/128: log(1 + j/128) from a table,
// log(1 + t) by a quartic (truncation < t⁵/5 < 6e−12).
inline std::int64_t log_q32(std::uint32_t x_raw, int frac_bits) noexcept {
  const int lz = detail::leading_zeros(x_raw);
  const int exponent = 31 - lz - frac_bits;
  const std::uint32_t m = x_raw << lz;  // Q.31 mantissa in [1, 2)
  const std::uint32_t j = (m >> 24) & 127u;
  const std::uint64_t r = m & ((std::uint32_t{1} << 24) - 1);  // m − (1 + j/128), Q.31
  const std::uint64_t t = detail::mul_round(r, fixed_tables::kLogInvQ31[j], 30);  // Q.32, < 2^25
  constexpr std::uint64_t kOneQ32 = std::uint64_t{1} << 32;
  constexpr std::uint64_t kThirdQ32 = 1431655765;  // 2^32 / 3
  // log(1 + t) = t(1 − t(1/2 − t(1/3 − t/4))).
  std::uint64_t p = kThirdQ32 - ((t + 2) >> 2);
  p = (std::uint64_t{1} << 31) - detail::mul_round(t, p, 32);
  p = kOneQ32 - detail::mul_round(t, p, 32);
  p = detail::mul_round(t, p, 32);
  constexpr std::int64_t kLn2Q40 = 762123384786;  // ln 2 · 2^40
  const std::int64_t e_part = fixed_detail::round_shift(exponent * kLn2Q40, 8);
  return e_part + static_cast<std::int64_t>(fixed_tables::kLogQ32[j]) + static_cast<std::int64_t>(p);
}

// round(√n) for n < 2^62. The top 32 bits of n (shifted by an even count) get their
// 16-bit root ⌊√top⌋ by three integer Newton steps with the 32-bit divide from a
// tangent-line seed above it, one more Newton step on the whole word refines that to
// within a few units, and an exact remainder check on n itself makes it round(√n) (the
// same result as a 31-step digit loop, about a fifth of its instructions on ARMv7-M).
inline std::uint32_t isqrt(std::uint64_t n) noexcept {
  if (n == 0) return 0;
  const int half_shift = __builtin_clzll(n) >> 1;        // n · 4^half_shift ∈ [2^62, 2^64)
  const std::uint64_t big = n << (2 * half_shift);
  const auto top = static_cast<std::uint32_t>(big >> 32);  // ≥ 2^30
  // √x ≤ (x + 2^31) / 2^16.5 (the tangent at 2^31), at most 6 % high on [2^30, 2^32);
  // Newton from above stays above and squares the relative error each step (6 % → 0.2 %
  // → 2·10⁻⁶ → below one unit), ending at ⌊√top⌋ or one more.
  std::uint32_t s = static_cast<std::uint32_t>(
      (static_cast<std::uint64_t>((top >> 1) + (std::uint32_t{1} << 30)) * 92682u) >> 32);
  for (int k = 0; k < 3; ++k) s = (s + top / s) >> 1;
  if (static_cast<std::uint64_t>(s) * s > top) --s;     // ⌊√top⌋ < 2^16
  // √big ≈ s·2^16 + (big − s²·2^32) / (s·2^17); the remainder is < (2s + 1)·2^32.
  const std::uint64_t rem = big - (static_cast<std::uint64_t>(s * s) << 32);
  const auto step = static_cast<std::uint32_t>(rem >> 17) / s;  // < 2^17
  std::uint64_t r = ((static_cast<std::uint64_t>(s) << 16) + step) >> half_shift;
  // Newton from below overshoots by at most a few units (and the shift truncates): make
  // r² − r < n ≤ r² + r, the condition for r = round(√n).
  for (int k = 0; k < 3; ++k) {
    if (r * r + r < n) ++r;
  }
  for (int k = 0; k < 3; ++k) {
    if (r * r - r >= n) --r;
  }
  return static_cast<std::uint32_t>(r);
}

// y ≈ 2^62 / m for a mantissa m ∈ [2^31, 2^32) (a Q.31 number in [1, 2)), i.e. 1/m in
// Q.31: seed from a 128-entry table (relative error < 2^−8), two Newton steps
// y ← y(2 − m·y); relative error < 2^−29 (the truncating steps dominate).
// m, y and 2 − m·y each fit 32 bits (y ∈ (2^30, 2^31], 2 − m·y ≈ 1 in Q.31), so each
// product is one UMULL.
inline std::uint64_t reciprocal_mantissa_q31(std::uint64_t m) noexcept {
  const auto m32 = static_cast<std::uint32_t>(m);
  std::uint32_t y = fixed_tables::kRecipSeedQ31[(m32 >> 24) & 127u];
  constexpr std::uint64_t kTwoQ31 = std::uint64_t{1} << 32;
  for (int step = 0; step < 2; ++step) {
    const auto e = static_cast<std::uint32_t>(kTwoQ31 - ((static_cast<std::uint64_t>(m32) * y) >> 31));  // 2 − m·y
    y = static_cast<std::uint32_t>((static_cast<std::uint64_t>(y) * e) >> 31);
  }
  return y;
}

// 1/v for a positive 64-bit integer v, as y · 2^−shift with y ≈ 2^30…2^31.
// Relative error < 2^−28 (mantissa truncation 2^−31 plus reciprocal_mantissa_q31).
struct Reciprocal {
  std::uint64_t y;
  int shift;
};
inline Reciprocal reciprocal_u64(std::uint64_t v) noexcept {  // v > 0
  const int lz = __builtin_clzll(v);
  const std::uint64_t m = (v << lz) >> 32;  // v ≈ (m / 2^31) · 2^(63 − lz)
  return {reciprocal_mantissa_q31(m), 94 - lz};
}

// n / d, where n is a raw value with n_frac fractional bits (|n| < 2^63), d the raw value
// whose reciprocal is `inv` (d_frac fractional bits), result with out_frac fractional
// bits, rounded to nearest and saturated to ±2^62. Relative error < 2^−27.
inline std::int64_t divide_by(std::int64_t n, int n_frac, const Reciprocal& inv, int d_frac,
                              int out_frac) noexcept {
  if (n == 0) return 0;
  const bool negative = n < 0;
  const std::uint64_t un = negative ? 0 - static_cast<std::uint64_t>(n) : static_cast<std::uint64_t>(n);
  const int lz = __builtin_clzll(un);
  const std::uint64_t nm = (un << lz) >> 32;  // n ≈ nm · 2^(32 − lz)
  const std::uint64_t q = nm * inv.y;         // < 2^63
  // n/d = nm·2^(32−lz−n_frac) · y·2^(d_frac−shift); the result carries out_frac bits.
  const int up = 32 - lz - n_frac + d_frac - inv.shift + out_frac;
  constexpr std::uint64_t kLimit = std::uint64_t{1} << 62;
  std::uint64_t mag = 0;
  if (up >= 0) {
    mag = (up >= 62 || q > (kLimit >> up)) ? kLimit : (q << up);
  } else if (up > -64) {
    mag = (q + (std::uint64_t{1} << (-up - 1))) >> -up;
  }
  if (mag > kLimit) mag = kLimit;
  return negative ? -static_cast<std::int64_t>(mag) : static_cast<std::int64_t>(mag);
}

// round(2^(2F) / x) saturated to 32 bits: the raw value of 1/x in Q(31−F).F.
// reciprocal_mantissa_q31, then an exact remainder check that makes the result
// correctly rounded (ties away from zero).
inline std::int32_t reciprocal_raw(std::int32_t x_raw, int frac_bits) noexcept {
  if (x_raw == 0) return static_cast<std::int32_t>(fixed_detail::kRawMax);
  const bool negative = x_raw < 0;
  const std::uint32_t ux = negative ? 0u - static_cast<std::uint32_t>(x_raw) : static_cast<std::uint32_t>(x_raw);
  const int lz = detail::leading_zeros(ux);
  const std::uint64_t y = reciprocal_mantissa_q31(static_cast<std::uint64_t>(ux) << lz);
  // 1/x = (y / 2^31) · 2^(lz − 31 + F) in real units; raw = y · 2^(2F + lz − 62).
  const int shift = 62 - lz - 2 * frac_bits;  // in [−29, 60] for 1 ≤ F ≤ 30
  std::int64_t q = shift >= 0 ? static_cast<std::int64_t>(y >> shift)
                              : static_cast<std::int64_t>(y << -shift);
  if (q > fixed_detail::kRawMax + 1) q = fixed_detail::kRawMax + 1;  // saturates below anyway
  // Exact correction: make |2^(2F) − q·x| ≤ x/2.
  const std::int64_t target = std::int64_t{1} << (2 * frac_bits);
  const auto sx = static_cast<std::int64_t>(ux);
  for (int step = 0; step < 3; ++step) {  // the Newton result is within ±3 of exact
    const std::int64_t rem = target - q * sx;
    if (2 * rem >= sx) {
      ++q;
    } else if (2 * rem < -sx) {
      --q;
    }
  }
  return fixed_detail::saturate(negative ? -q : q);
}

// sin and cos of an angle given as a fraction of a turn (2^64 = one full turn), in Q.30.
// 256 steps per turn from a quarter-wave table; inside a step (δ < 2π/256) the
// angle-sum formula with sin δ ≈ δ − δ³/6, cos δ ≈ 1 − δ²/2 + δ⁴/24 (truncation < 8e−11).
struct SinCos {
  std::int32_t sin_q30;
  std::int32_t cos_q30;
};
inline SinCos sincos_q30(std::uint64_t turn) noexcept {
  const auto step = static_cast<std::uint32_t>(turn >> 56);
  const auto within = static_cast<std::uint32_t>(turn >> 24);  // Q.32 fraction of a step
  constexpr std::uint32_t kStepRadQ32 = 105414357;                // (2π/256) · 2^32
  const auto mul_round32 = [](std::uint32_t x, std::uint32_t y) {  // x·y / 2^32, rounded
    return static_cast<std::uint32_t>((static_cast<std::uint64_t>(x) * y + (std::uint64_t{1} << 31)) >> 32);
  };
  const std::uint32_t d = mul_round32(within, kStepRadQ32);  // δ [rad], Q.32, < 2^27
  const std::uint32_t d2 = mul_round32(d, d);
  const std::uint32_t d4_24 = mul_round32(d2, d2) / 24;
  // cos δ = 1 − (δ²/2 − δ⁴/24) and sin δ = δ − δ³/6 in Q.31; the products below take
  // 1 − cos δ (< 2^24), a 32-bit value: c·cos δ = c·2^31 − c·(1 − cos δ).
  const auto one_minus_cos_d = static_cast<std::int32_t>((((d2 >> 1) - d4_24) + 1) >> 1);  // Q.31
  const auto sin_d = static_cast<std::int32_t>((d - mul_round32(d2, d) / 6) >> 1);          // Q.31
  const std::uint32_t quadrant = step >> 6;
  const std::uint32_t k = step & 63u;
  const auto a = static_cast<std::int64_t>(fixed_tables::kSinQ31[k]);       // sin(kπ/128), ≤ 2^31
  const auto b = static_cast<std::int64_t>(fixed_tables::kSinQ31[64 - k]);  // cos(kπ/128)
  std::int64_t s = 0, c = 0;
  switch (quadrant) {
    case 0: s = a; c = b; break;
    case 1: s = b; c = -a; break;
    case 2: s = -a; c = -b; break;
    default: s = -b; c = a; break;
  }
  const auto times = [](std::int64_t x, std::int32_t y) { return x * y; };  // |x| ≤ 2^31
  // Q.31 · Q.31 = Q.62 → Q.30.
  const std::int64_t sin_v = fixed_detail::round_shift(
      s * (std::int64_t{1} << 31) - times(s, one_minus_cos_d) + times(c, sin_d), 32);
  const std::int64_t cos_v = fixed_detail::round_shift(
      c * (std::int64_t{1} << 31) - times(c, one_minus_cos_d) - times(s, sin_d), 32);
  return {static_cast<std::int32_t>(sin_v), static_cast<std::int32_t>(cos_v)};
}

// The angle x_raw · 2^−F [rad] as a fraction of a turn, modulo one turn: the product
// wraps modulo 2^64 on purpose (that is the angle's periodicity).
inline std::uint64_t radians_to_turn(std::int32_t x_raw, int frac_bits) noexcept {
  constexpr std::uint64_t kTurnPerRadQ64 = 2935890503282001226u;  // 2^64 / 2π
  const std::uint64_t k = (kTurnPerRadQ64 + (std::uint64_t{1} << frac_bits >> 1)) >> frac_bits;
  return static_cast<std::uint64_t>(static_cast<std::int64_t>(x_raw)) * k;
}

}  // namespace pvg::fixed_fn
