// The one place where the core touches elementary functions. Algorithms call
// pvg::math::exp(x) and friends; a scalar type plugs in by specialising Math<S>.
// double forwards to <cmath>; float takes its exp, log and sincos from
// float_functions.hpp (inlinable, constant cost) and the rest from <cmath>; the fixed-point type brings its own.
#pragma once

#include <cmath>
#include <limits>

#include "pvg/math/float_functions.hpp"

namespace pvg::math {

template <typename S>
struct Math;  // Specialise for each scalar the core runs on.

template <typename S>
struct FloatingMath {
  static constexpr S from_double(double v) noexcept { return static_cast<S>(v); }
  static constexpr double to_double(S v) noexcept { return static_cast<double>(v); }
  static S exp(S x) noexcept { return std::exp(x); }
  static S log(S x) noexcept { return std::log(x); }
  static S sqrt(S x) noexcept { return std::sqrt(x); }
  static S sin(S x) noexcept { return std::sin(x); }
  static S cos(S x) noexcept { return std::cos(x); }
  static S abs(S x) noexcept { return std::fabs(x); }
  static S reciprocal(S x) noexcept { return S(1) / x; }
  static bool is_finite(S x) noexcept { return std::isfinite(x); }
  static constexpr S lowest() noexcept { return std::numeric_limits<S>::lowest(); }
};

template <>
struct Math<float> : FloatingMath<float> {
  static float exp(float x) noexcept { return exp_f32(x); }
  static float exp_nonpositive(float x) noexcept { return exp_nonpositive_f32(x); }
  static void exp_nonpositive_pair(float x0, float x1, float& y0, float& y1) noexcept {
    exp_nonpositive_f32x2(x0, x1, y0, y1);
  }
  static void sincos(float x, float& s, float& c) noexcept { sincos_f32(x, s, c); }
  static void log_pair(float x0, float x1, float& y0, float& y1) noexcept { log_f32x2(x0, x1, y0, y1); }
  static float log(float x) noexcept { return log_f32(x); }
};
template <>
struct Math<double> : FloatingMath<double> {};

// Compile-time constant in the scalar S (for fixed point this rounds once, at compile time).
template <typename S>
constexpr S cst(double v) noexcept {
  return Math<S>::from_double(v);
}
template <typename S>
constexpr double to_double(S v) noexcept {
  return Math<S>::to_double(v);
}
template <typename S>
S exp(S x) noexcept {
  return Math<S>::exp(x);
}
// e^x where the caller knows x ≤ 0 (or NaN): the value exp(x) gives, by a shorter path
// where the scalar has one (float: exp_nonpositive_f32); else exp itself. Not checked
// (it is on the tick path): the callers' arguments are ≤ 0 by construction.
template <typename S>
S exp_nonpositive(S x) noexcept {
  if constexpr (requires { Math<S>::exp_nonpositive(x); }) {
    return Math<S>::exp_nonpositive(x);
  } else {
    return Math<S>::exp(x);
  }
}
// Two of them, each the same value as exp_nonpositive alone; where the scalar has a
// paired form (float: the two evaluations interleaved for an in-order FPU), that one.
template <typename S>
void exp_nonpositive_pair(S x0, S x1, S& y0, S& y1) noexcept {
  if constexpr (requires { Math<S>::exp_nonpositive_pair(x0, x1, y0, y1); }) {
    Math<S>::exp_nonpositive_pair(x0, x1, y0, y1);
  } else {
    y0 = exp_nonpositive(x0);
    y1 = exp_nonpositive(x1);
  }
}
template <typename S>
S log(S x) noexcept {
  return Math<S>::log(x);
}
// Two logs, each the same value as log alone (float: interleaved, log_f32x2).
template <typename S>
void log_pair(S x0, S x1, S& y0, S& y1) noexcept {
  if constexpr (requires { Math<S>::log_pair(x0, x1, y0, y1); }) {
    Math<S>::log_pair(x0, x1, y0, y1);
  } else {
    y0 = Math<S>::log(x0);
    y1 = Math<S>::log(x1);
  }
}
template <typename S>
S sqrt(S x) noexcept {
  return Math<S>::sqrt(x);
}
template <typename S>
S sin(S x) noexcept {
  return Math<S>::sin(x);
}
template <typename S>
S cos(S x) noexcept {
  return Math<S>::cos(x);
}
// sin x and cos x of one angle, |x| ≤ 64 for float (math/angle.hpp reduces the rest):
// one shared reduction where the scalar has it (float: sincos_f32), else sin and cos.
template <typename S>
void sincos(S x, S& s, S& c) noexcept {
  if constexpr (requires { Math<S>::sincos(x, s, c); }) {
    Math<S>::sincos(x, s, c);
  } else {
    s = Math<S>::sin(x);
    c = Math<S>::cos(x);
  }
}
template <typename S>
S abs(S x) noexcept {
  return Math<S>::abs(x);
}
template <typename S>
S reciprocal(S x) noexcept {
  return Math<S>::reciprocal(x);
}
template <typename S>
bool is_finite(S x) noexcept {
  return Math<S>::is_finite(x);
}
template <typename S>
S min(S a, S b) noexcept {
  return b < a ? b : a;
}
template <typename S>
S max(S a, S b) noexcept {
  return a < b ? b : a;
}
template <typename S>
S clamp(S x, S lo, S hi) noexcept {
  return x < lo ? lo : (hi < x ? hi : x);
}

}  // namespace pvg::math
