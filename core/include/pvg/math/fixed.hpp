// A Q-format fixed-point number: 32-bit two's-complement storage with FracBits
// fractional bits (Q(31−F).F), 64-bit intermediates, chosen at compile time.
//
// Rules every operation follows (tests/fixed/fixed_scalar_test.cpp checks them):
//   * Saturation, never wrap-around: a result beyond the range becomes the nearest
//     end, max() = (2³¹−1)·2^−F or lowest() = −2³¹·2^−F.
//   * Rounding to nearest, ties away from zero, wherever bits are dropped
//     (×, /, format changes, from_double). So −(a·b) == (−a)·b exactly.
//   * Division by zero saturates towards the sign of the dividend (0/0 is 0).
//   * Negating lowest() gives max() (the one value whose negation does not fit).
// There is no NaN or infinity: every value is finite; overflow shows as saturation.
#pragma once

#include <bit>
#include <cstdint>

namespace pvg {

namespace fixed_detail {

inline constexpr std::int64_t kRawMax = 2147483647;    // 2³¹ − 1
inline constexpr std::int64_t kRawMin = -2147483648LL;  // −2³¹

// v fits 32 bits iff its high word is the sign extension of its low word: one compare
// of the two words (a branch not taken) instead of two 64-bit compares.
constexpr std::int32_t saturate(std::int64_t v) noexcept {
  const auto lo = static_cast<std::int32_t>(v);  // modular (C++20)
  if (static_cast<std::int32_t>(v >> 32) == (lo >> 31)) [[likely]] return lo;
  return static_cast<std::int32_t>(v < 0 ? kRawMin : kRawMax);
}

// v · 2^−shift rounded to nearest, ties away from zero; shift ≤ 0 multiplies by 2^−shift.
// |v| < 2⁶² for shift > 0 (always true for a product of two 32-bit values).
constexpr std::int64_t round_shift(std::int64_t v, int shift) noexcept {
  if (shift <= 0) return v * (std::int64_t{1} << -shift);
  const std::int64_t half = std::int64_t{1} << (shift - 1);
  return (v + half - (v < 0 ? 1 : 0)) >> shift;  // arithmetic shift (C++20)
}

// v · 2^−shift as a saturated 32-bit raw value: rounds for shift > 0 (|v| < 2⁶²),
// saturates instead of overflowing for shift ≤ 0.
constexpr std::int32_t shift_to_raw(std::int64_t v, int shift) noexcept {
  if (shift > 0) return saturate(round_shift(v, shift));
  const std::int64_t limit = kRawMax >> -shift;
  if (v > limit) return static_cast<std::int32_t>(kRawMax);
  if (v < -limit - 1) return static_cast<std::int32_t>(kRawMin);
  return static_cast<std::int32_t>(v * (std::int64_t{1} << -shift));
}

// Rounded quotient n / d (d ≠ 0), ties away from zero.
constexpr std::int64_t round_div(std::int64_t n, std::int64_t d) noexcept {
  const bool negative = (n < 0) != (d < 0);
  const std::uint64_t un = n < 0 ? 0 - static_cast<std::uint64_t>(n) : static_cast<std::uint64_t>(n);
  const std::uint64_t ud = d < 0 ? 0 - static_cast<std::uint64_t>(d) : static_cast<std::uint64_t>(d);
  const std::uint64_t q = (un + ud / 2) / ud;
  return negative ? -static_cast<std::int64_t>(q) : static_cast<std::int64_t>(q);
}

}  // namespace fixed_detail

template <int FracBits>
class Fixed {
  static_assert(FracBits >= 1 && FracBits <= 30, "Fixed<F>: 1 ≤ F ≤ 30 fractional bits");

 public:
  static constexpr int kFracBits = FracBits;
  static constexpr int kIntBits = 31 - FracBits;  // magnitude bits left of the point

  // Trivial, like double: `Fixed x;` is uninitialised, `Fixed x{}` is zero.
  constexpr Fixed() noexcept = default;
  // The integer v (saturated). Lets generic code write S(0), S(1).
  constexpr explicit Fixed(int v) noexcept
      : raw_(fixed_detail::saturate(static_cast<std::int64_t>(v) * kOne)) {}

  static constexpr Fixed from_raw(std::int32_t raw) noexcept {
    Fixed f;
    f.raw_ = raw;
    return f;
  }
  // Saturating, rounding conversion from a wider raw value in the same format.
  static constexpr Fixed from_wide(std::int64_t raw) noexcept {
    return from_raw(fixed_detail::saturate(raw));
  }
  // Conversion from double: for constants (evaluated at compile time) and for loading
  // models, never on the tick path. NaN becomes 0; ±inf and out-of-range values saturate.
  static constexpr Fixed from_double(double v) noexcept {
    if (!(v == v)) return Fixed(0);
    const double scaled = v * static_cast<double>(kOne);
    if (scaled >= static_cast<double>(fixed_detail::kRawMax)) return max();
    if (scaled <= static_cast<double>(fixed_detail::kRawMin)) return lowest();
    const auto r = scaled >= 0 ? static_cast<std::int64_t>(scaled + 0.5)
                               : -static_cast<std::int64_t>(-scaled + 0.5);
    return from_wide(r);
  }
  // Conversion from float in integer arithmetic alone (no soft double on an FPU-less
  // part): the float's exact value, rounded as from_double rounds it, so the result is
  // from_double(double(v)) bit for bit (tests/fixed). For values loaded at boot.
  static constexpr Fixed from_float(float v) noexcept {
    const auto bits = std::bit_cast<std::uint32_t>(v);
    const bool negative = (bits >> 31) != 0;
    const auto biased = static_cast<int>((bits >> 23) & 0xFFu);
    const std::int64_t fraction = bits & 0x7FFFFFu;
    if (biased == 0xFF) return fraction != 0 ? Fixed(0) : (negative ? lowest() : max());
    // |v| = m · 2^(e − 150) with m < 2^24 (subnormals: e = 1, no hidden bit); raw = |v| · 2^F.
    const std::int64_t m = biased == 0 ? fraction : (fraction | 0x800000);
    const int shift = (biased == 0 ? 1 : biased) - 150 + FracBits;
    std::int64_t magnitude = 0;
    if (shift >= 0) {
      if (shift > 39 && m != 0) return negative ? lowest() : max();
      magnitude = m << shift;  // < 2^63
      if (!negative && magnitude >= fixed_detail::kRawMax) return max();
      if (negative && magnitude >= -fixed_detail::kRawMin) return lowest();
    } else if (shift >= -40) {
      magnitude = (m + (std::int64_t{1} << (-shift - 1))) >> -shift;  // half away from zero
    }  // else |raw| < 2^−16: 0
    return from_wide(negative ? -magnitude : magnitude);
  }
  constexpr double to_double() const noexcept {
    return static_cast<double>(raw_) / static_cast<double>(kOne);
  }
  constexpr std::int32_t raw() const noexcept { return raw_; }

  static constexpr Fixed max() noexcept { return from_raw(2147483647); }
  static constexpr Fixed lowest() noexcept { return from_raw(-2147483647 - 1); }
  static constexpr Fixed epsilon() noexcept { return from_raw(1); }  // one LSB, 2^−F

  friend constexpr Fixed operator+(Fixed a, Fixed b) noexcept {
    return from_wide(static_cast<std::int64_t>(a.raw_) + b.raw_);
  }
  friend constexpr Fixed operator-(Fixed a, Fixed b) noexcept {
    return from_wide(static_cast<std::int64_t>(a.raw_) - b.raw_);
  }
  friend constexpr Fixed operator-(Fixed a) noexcept {
    return from_wide(-static_cast<std::int64_t>(a.raw_));
  }
  friend constexpr Fixed operator+(Fixed a) noexcept { return a; }
  friend constexpr Fixed operator*(Fixed a, Fixed b) noexcept {
    return from_wide(fixed_detail::round_shift(static_cast<std::int64_t>(a.raw_) * b.raw_, FracBits));
  }
  friend constexpr Fixed operator/(Fixed a, Fixed b) noexcept {
    if (b.raw_ == 0) return a.raw_ > 0 ? max() : (a.raw_ < 0 ? lowest() : Fixed(0));
    return from_wide(fixed_detail::round_div(static_cast<std::int64_t>(a.raw_) * kOne, b.raw_));
  }
  constexpr Fixed& operator+=(Fixed b) noexcept { return *this = *this + b; }
  constexpr Fixed& operator-=(Fixed b) noexcept { return *this = *this - b; }
  constexpr Fixed& operator*=(Fixed b) noexcept { return *this = *this * b; }
  constexpr Fixed& operator/=(Fixed b) noexcept { return *this = *this / b; }

  friend constexpr bool operator==(Fixed a, Fixed b) noexcept { return a.raw_ == b.raw_; }
  friend constexpr bool operator!=(Fixed a, Fixed b) noexcept { return a.raw_ != b.raw_; }
  friend constexpr bool operator<(Fixed a, Fixed b) noexcept { return a.raw_ < b.raw_; }
  friend constexpr bool operator>(Fixed a, Fixed b) noexcept { return a.raw_ > b.raw_; }
  friend constexpr bool operator<=(Fixed a, Fixed b) noexcept { return a.raw_ <= b.raw_; }
  friend constexpr bool operator>=(Fixed a, Fixed b) noexcept { return a.raw_ >= b.raw_; }

 private:
  static constexpr std::int64_t kOne = std::int64_t{1} << FracBits;
  std::int32_t raw_;
};

// Format change with rounding (to fewer fractional bits) and saturation.
template <int To, int From>
constexpr Fixed<To> fixed_cast(Fixed<From> v) noexcept {
  return Fixed<To>::from_raw(fixed_detail::shift_to_raw(v.raw(), From - To));
}

// a·b straight into the format To, rounded once (no intermediate rounding to A or B).
template <int To, int A, int B>
constexpr Fixed<To> fixed_mul(Fixed<A> a, Fixed<B> b) noexcept {
  return Fixed<To>::from_raw(
      fixed_detail::shift_to_raw(static_cast<std::int64_t>(a.raw()) * b.raw(), A + B - To));
}

// |v|, saturating (|lowest()| is max()). Found by ADL, so Eigen's numext::abs uses it.
template <int F>
constexpr Fixed<F> abs(Fixed<F> v) noexcept {
  return v.raw() < 0 ? -v : v;
}

}  // namespace pvg
