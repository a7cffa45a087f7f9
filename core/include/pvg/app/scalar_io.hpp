// Integer ↔ scalar conversions at the bus edge. For float and double they are plain
// casts (no double arithmetic on a float-only FPU); a fixed-point scalar (pvg::Fixed)
// converts in 64-bit integer arithmetic, rounded once, so the conversions are exact
// to its LSB, never saturate in between, and need no floating point at all (the
// Cortex-M3 tick path); any other scalar goes through its Math<S> double conversions.
#pragma once

#include <cstdint>
#include <type_traits>

#include "pvg/math/fixed.hpp"
#include "pvg/math/scalar.hpp"

namespace pvg::app {

namespace detail {
template <typename S>
struct IsFixed : std::false_type {};
template <int F>
struct IsFixed<Fixed<F>> : std::true_type {};

// n / d rounded to nearest, ties away from zero (d > 0).
constexpr std::int64_t round_div_pos(std::int64_t n, std::int64_t d) noexcept {
  return n >= 0 ? (n + d / 2) / d : -((-n + d / 2) / d);
}
constexpr std::int32_t clamp32(std::int64_t v, std::int32_t lo, std::int32_t hi) noexcept {
  return static_cast<std::int32_t>(v < lo ? lo : (v > hi ? hi : v));
}
}  // namespace detail

template <typename S>
inline constexpr bool kIsFixed = detail::IsFixed<S>::value;

template <typename S>
S from_int(std::int64_t v) noexcept {
  if constexpr (std::is_floating_point_v<S>) {
    // Through 32 bits: a float-only FPU converts int32 in one instruction, while a 64-bit
    // conversion is a libgcc soft-float routine. Beyond 32 bits (no bus value is): two
    // exact halves.
    if (v >= INT32_MIN && v <= INT32_MAX) return static_cast<S>(static_cast<std::int32_t>(v));
    const auto high = static_cast<std::int32_t>(v >> 32);
    const auto low = static_cast<std::uint32_t>(v & 0xFFFFFFFF);
    return static_cast<S>(high) * static_cast<S>(4294967296.0) + static_cast<S>(low);
  } else if constexpr (kIsFixed<S>) {
    constexpr std::int64_t kMax = std::int64_t{1} << 40;  // beyond any Fixed range: saturates
    return S::from_wide((v > kMax ? kMax : (v < -kMax ? -kMax : v)) * (std::int64_t{1} << S::kFracBits));
  } else {
    return math::cst<S>(static_cast<double>(v));
  }
}

// Nearest integer, saturated to [lo, hi]; NaN gives 0.
template <typename S>
std::int32_t round_clamped(S v, std::int32_t lo, std::int32_t hi) noexcept {
  if constexpr (kIsFixed<S>) {
    return detail::clamp32(fixed_detail::round_shift(v.raw(), S::kFracBits), lo, hi);
  } else {
    if (!math::is_finite(v)) {
      if (!(v == v)) return 0;
      return S(0) < v ? hi : lo;
    }
    if constexpr (std::is_floating_point_v<S>) {
      if (!(v < static_cast<S>(hi))) return hi;
      if (!(static_cast<S>(lo) < v)) return lo;
      const S r = v < S(0) ? v - S(0.5) : v + S(0.5);
      return static_cast<std::int32_t>(r);  // truncation towards zero of v ± ½
    } else {
      const double d = math::to_double(v);
      if (!(d < hi)) return hi;
      if (!(lo < d)) return lo;
      return static_cast<std::int32_t>(d < 0 ? d - 0.5 : d + 0.5);
    }
  }
}

// v · mul / div to the nearest integer, saturated to [lo, hi] (div > 0). Floating point:
// exactly v · S(mul) / S(div), rounded (the app's formulas before fixed point). Fixed
// point: one rounding of the exact quotient; needs |mul| ≤ 2³¹ and div · 2^F < 2⁶³.
template <typename S>
std::int32_t round_scaled(S v, std::int64_t mul, std::int64_t div, std::int32_t lo, std::int32_t hi) noexcept {
  if constexpr (kIsFixed<S>) {
    if (div <= 0) return v.raw() > 0 ? hi : (v.raw() < 0 ? lo : detail::clamp32(0, lo, hi));  // like v/0 in float
    const std::int64_t num = static_cast<std::int64_t>(v.raw()) * mul;  // < 2⁶²
    return detail::clamp32(detail::round_div_pos(num, div << S::kFracBits), lo, hi);
  } else {
    return round_clamped(v * from_int<S>(mul) / from_int<S>(div), lo, hi);
  }
}

// Fixed point: v · mul / div rounded down (towards −∞), saturated to [lo, hi].
template <typename S>
std::int32_t floor_scaled(S v, std::int64_t mul, std::int64_t div, std::int32_t lo, std::int32_t hi) noexcept {
  static_assert(kIsFixed<S>, "floating point rounds down with round_clamped(x - 0.5)");
  if (div <= 0) return v.raw() > 0 ? hi : (v.raw() < 0 ? lo : detail::clamp32(0, lo, hi));
  const std::int64_t num = static_cast<std::int64_t>(v.raw()) * mul;
  const std::int64_t d = div << S::kFracBits;
  const std::int64_t q = num / d;
  return detail::clamp32(num % d < 0 ? q - 1 : q, lo, hi);
}

// num / den as S (den > 0), for a fixed-point S rounded once: the integer part and the
// remainder's fraction apart, so |num| may use all 63 bits. Floating point: S(num)/S(den).
template <typename S>
S ratio(std::int64_t num, std::int64_t den) noexcept {
  if constexpr (kIsFixed<S>) {
    if (den <= 0) return num > 0 ? S::max() : (num < 0 ? S::lowest() : S(0));
    const std::int64_t whole = num / den, rest = num % den;  // rest has num's sign, |rest| < den < 2³²
    constexpr std::int64_t kMax = std::int64_t{1} << 40;
    const std::int64_t w = whole > kMax ? kMax : (whole < -kMax ? -kMax : whole);
    return S::from_wide(w * (std::int64_t{1} << S::kFracBits) +
                        detail::round_div_pos(rest * (std::int64_t{1} << S::kFracBits), den));
  } else {
    return from_int<S>(num) / from_int<S>(den);
  }
}

// An encoder reading in radians: 2π · counts / counts_per_rev (counts_per_rev > 0).
// Fixed point: whole turns and the remainder apart, 2π carried with 11 guard bits, one
// rounding: within ½ LSB + 2⁻¹² LSB per turn of the exact angle, for any counts
// (readings beyond the scalar's range saturate).
template <typename S>
S angle_from_counts(std::int32_t counts, std::int32_t counts_per_rev, S rad_per_count) noexcept {
  if constexpr (kIsFixed<S>) {
    static_assert(S::kFracBits <= 18, "rest · 2π · 2^(F+11) must fit 63 bits for any 31-bit rest");
    constexpr int kGuard = 11;
    constexpr double kTwoPi = 6.283185307179586;
    constexpr std::int64_t kTwoPiQ = static_cast<std::int64_t>(kTwoPi * double(std::int64_t{1} << (S::kFracBits + kGuard)) + 0.5);
    constexpr std::int64_t kMaxTurns = std::int64_t{1} << 20;  // far beyond any Fixed range
    if (counts_per_rev <= 0) return S(0);
    std::int64_t whole = counts / counts_per_rev;
    const std::int64_t rest = counts % counts_per_rev;
    whole = whole > kMaxTurns ? kMaxTurns : (whole < -kMaxTurns ? -kMaxTurns : whole);
    const std::int64_t wide = whole * kTwoPiQ + detail::round_div_pos(rest * kTwoPiQ, counts_per_rev);
    return S::from_wide(fixed_detail::round_shift(wide, kGuard));
  } else {
    (void)counts_per_rev;
    return from_int<S>(counts) * rad_per_count;
  }
}

}  // namespace pvg::app
