// Integer ↔ scalar conversions at the bus edge. For float and double they are plain
// casts (no double arithmetic on a float-only FPU); any other scalar goes through its
// Math<S> double conversions, which it defines.
#pragma once

#include <cstdint>
#include <type_traits>

#include "pvg/math/scalar.hpp"

namespace pvg::app {

template <typename S>
S from_int(std::int64_t v) noexcept {
  if constexpr (std::is_floating_point_v<S>) {
    return static_cast<S>(v);
  } else {
    return math::cst<S>(static_cast<double>(v));
  }
}

// Nearest integer, saturated to [lo, hi]; NaN gives 0.
template <typename S>
std::int32_t round_clamped(S v, std::int32_t lo, std::int32_t hi) noexcept {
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

}  // namespace pvg::app
