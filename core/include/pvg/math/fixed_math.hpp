// Math<Fixed<F>>: the elementary functions the core calls (pvg/math/scalar.hpp), for
// any Q format, built on the integer cores of fixed_functions.hpp. Each result is the
// core's value rounded once into Q(31−F).F, so its error is the core's bound plus at
// most ½ LSB of the format; documented domains:
//   exp(x)        x ≤ 0 (x > 0 returns 1: callers only pass x − max)
//   log(x)        x > 0 (x ≤ 0 returns lowest(); results beyond the range saturate)
//   sqrt(x)       x ≥ 0, correctly rounded (x < 0 returns 0)
//   reciprocal(x) x ≠ 0, correctly rounded, saturating (1/0 returns max())
//   sin, cos      any x
//   abs           saturating; is_finite always true (fixed point has no NaN or ∞)
#pragma once

#include "pvg/math/fixed.hpp"
#include "pvg/math/fixed_functions.hpp"
#include "pvg/math/scalar.hpp"

namespace pvg::math {

template <int F>
struct Math<Fixed<F>> {
  using S = Fixed<F>;
  static constexpr S from_double(double v) noexcept { return S::from_double(v); }
  static constexpr double to_double(S v) noexcept { return v.to_double(); }

  static S exp(S x) noexcept {
    const std::int32_t r = fixed_fn::exp_q30(static_cast<std::int64_t>(x.raw()) * (std::int64_t{1} << (32 - F)));
    return S::from_raw(fixed_detail::shift_to_raw(r, 30 - F));
  }
  static S log(S x) noexcept {
    if (x.raw() <= 0) return S::lowest();
    return S::from_raw(fixed_detail::shift_to_raw(
        fixed_fn::log_q32(static_cast<std::uint32_t>(x.raw()), F), 32 - F));
  }
  static S sqrt(S x) noexcept {
    if (x.raw() <= 0) return S(0);
    return S::from_raw(static_cast<std::int32_t>(
        fixed_fn::isqrt(static_cast<std::uint64_t>(x.raw()) << F)));
  }
  static S reciprocal(S x) noexcept { return S::from_raw(fixed_fn::reciprocal_raw(x.raw(), F)); }
  static S sin(S x) noexcept {
    return from_q30(fixed_fn::sincos_q30(fixed_fn::radians_to_turn(x.raw(), F)).sin_q30);
  }
  static S cos(S x) noexcept {
    return from_q30(fixed_fn::sincos_q30(fixed_fn::radians_to_turn(x.raw(), F)).cos_q30);
  }
  static constexpr S abs(S x) noexcept { return pvg::abs(x); }
  static constexpr bool is_finite(S) noexcept { return true; }
  static constexpr S lowest() noexcept { return S::lowest(); }

 private:
  static S from_q30(std::int32_t v) noexcept { return S::from_raw(fixed_detail::shift_to_raw(v, 30 - F)); }
};

}  // namespace pvg::math

namespace pvg {
// For Eigen's numext::sqrt (found by ADL); the core itself calls math::sqrt.
template <int F>
Fixed<F> sqrt(Fixed<F> x) noexcept {
  return math::Math<Fixed<F>>::sqrt(x);
}
}  // namespace pvg
