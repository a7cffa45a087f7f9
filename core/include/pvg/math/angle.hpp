// A joint angle for sin/cos at a bounded cost, whatever the input.
//
// Within ±64 rad (ten turns, beyond any arm joint's range: the Panda's widest reaches
// 3.75 rad) the angle is used as it is, bit for bit; float's sincos_f32 reduces it at one
// cost (double's <cmath> with Cody–Waite). Beyond that is a corrupted or mis-scaled
// position, which libm's sinf/cosf would reduce with Payne–Hanek, about 2 000
// instructions per call on the Cortex-M4F (docs/timing.md), and which sincos_f32 does
// not reduce accurately. Here it is reduced into [−π, π] first:
//   k = nearest(θ / 2π) by the 1.5·2²³ rounding trick (round to nearest, no libm call);
//   θ − k·2π in two fused steps (2π split into a high and a low part), exact enough
//     for |k| < 2²², about 2.6·10⁷ rad.
// Beyond that a float has no fraction of a turn left in θ, so the angle means nothing;
// it is taken as 0. NaN stays NaN. Fixed point reduces every angle exactly in integers
// already (fixed_functions.hpp), so it passes through.
#pragma once

#include <cmath>
#include <type_traits>

namespace pvg::math {

template <typename S>
S reduce_angle(S angle_rad) noexcept {
  if constexpr (std::is_floating_point_v<S>) {
    constexpr S kPassRad = S(64);
    if (!(angle_rad < -kPassRad || kPassRad < angle_rad)) return angle_rad;  // any joint range, and NaN
    constexpr S kTurnsPerRad = S(0.15915494309189533577);
    constexpr S kTwoPiHigh = S(6.28318548202514648438);  // float(2π)
    constexpr S kTwoPiLow = S(6.28318530717958647692 - 6.28318548202514648438);
    constexpr S kRoundMagic = S(12582912.0);  // 1.5 · 2²³: adding it rounds to an integer (float)
    constexpr S kMaxTurns = S(4194304.0);     // 2²²
    const S turns = angle_rad * kTurnsPerRad;
    if (!(-kMaxTurns < turns && turns < kMaxTurns)) return S(0);  // also ±∞
    S k;
    if constexpr (std::is_same_v<S, float>) {
      k = (turns + kRoundMagic) - kRoundMagic;
    } else {
      k = std::nearbyint(turns);
    }
    return std::fma(-k, kTwoPiLow, std::fma(-k, kTwoPiHigh, angle_rad));
  } else {
    return angle_rad;
  }
}

}  // namespace pvg::math
