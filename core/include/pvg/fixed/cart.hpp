// The virtual mechanism's step (eq. 6–7) and the force cap, in fixed point: the same
// equations as pvg/guide/virtual_mechanism.hpp and pvg/safety/envelope.hpp, with two
// rounding-aware choices:
//   * the applied phase rate is the clamped rate itself, clamped further to what keeps
//     s in [0, 1] (bounds −s·f, (1 − s)·f for a tick rate f), instead of (s_next − s)/dt:
//     that difference carries the rounding of s times f;
//   * |F| for the cap is taken from a 64-bit sum of squares, so a force beyond √max of
//     the format (90 N in Q13.18) is still capped along its own direction.
#pragma once

#include <array>
#include <cstdint>

#include "pvg/fixed/gmr.hpp"
#include "pvg/fixed/params.hpp"
#include "pvg/guide/virtual_mechanism.hpp"
#include "pvg/safety/faults.hpp"

namespace pvg::fixed {

// CartStep (pvg/guide/virtual_mechanism.hpp) with the phase kept in Unit: one Q13.18
// LSB of phase is 3.8e−6, i.e. ~4e−6 m of rail per tick, which moves balanced weights
// by up to 1e−3 far from the guides; in Q1.30 the phase's rounding is negligible.
struct CartStep {
  Unit next_phase{};                 // s after this tick, in [0, 1]
  Scalar phase_rate_per_s{};         // the ṡ actually applied
  Vec3<Scalar> force_n{Vec3<Scalar>::Zero()};  // F_vm on the hand [N], eq. 7
};

namespace detail {
// K·a + B·b with a, b in Pose, as one 64-bit sum per component rounded and saturated
// once: a sum of separately saturated terms could cancel to the wrong sign; this keeps
// the sign of the exact result. Each 32×32 product is truncated into Q.30 (12 bits below
// the result's LSB) so the six always fit 64 bits; kBias re-centres the truncations.
inline Vec3<Scalar> gains_times(const Mat3<Scalar>& k, const std::array<std::int32_t, 3>& a,
                                const Mat3<Scalar>& b, const std::array<std::int32_t, 3>& v) noexcept {
  constexpr int kDrop = kScalarFracBits + kPoseFracBits - 30;  // products kept in Q.30
  constexpr std::int64_t kBias = 3;                            // ½ LSB of Q.30 per product
  Vec3<Scalar> out;
  for (int r = 0; r < 3; ++r) {
    std::int64_t acc = kBias;
    for (int c = 0; c < 3; ++c) {
      const auto i = static_cast<std::size_t>(c);
      acc += (mul_wide(k(r, c).raw(), a[i]) >> kDrop) + (mul_wide(b(r, c).raw(), v[i]) >> kDrop);
    }
    out(r) = Scalar::from_raw(fixed_detail::shift_to_raw(acc, 30 - kScalarFracBits));
  }
  return out;
}
inline std::int32_t clamp_pose(std::int64_t v) noexcept { return fixed_detail::saturate(v); }

// round(rate / f) in Q.30 for a rate in Q.18 with |rate| < 2^31 and f ≤ 10 000 Hz
// (ParamRanges::kMaxTickRate): two 32-bit divides, exact (the remainder times 2^12 stays
// below 2^26), ties away from zero.
inline std::int64_t divide_by_rate(std::int64_t rate_q18, std::uint32_t hz) noexcept {
  constexpr int kUp = kUnitFracBits - kScalarFracBits;
  const auto mag = static_cast<std::uint32_t>(rate_q18 < 0 ? -rate_q18 : rate_q18);
  const std::uint32_t whole = mag / hz;
  const std::uint32_t rest = mag - whole * hz;
  const std::uint64_t q = (static_cast<std::uint64_t>(whole) << kUp) + ((rest << kUp) + hz / 2) / hz;
  return rate_q18 < 0 ? -static_cast<std::int64_t>(q) : static_cast<std::int64_t>(q);
}
}  // namespace detail

inline CartStep step_cart(const Rail& rail, Unit phase, const Vec3<Pose>& hand_pos_m,
                          const Vec3<Pose>& hand_vel_mps, const Params& params) noexcept {
  using fixed_detail::round_shift;
  const Vec3<Scalar>& jac = rail.d_mean_ds;
  std::array<std::int32_t, 3> offset{}, minus_offset{}, hand_vel{};  // x_r − μ, μ − x_r, ẋ_r (Pose raw)
  for (int a = 0; a < 3; ++a) {
    const auto i = static_cast<std::size_t>(a);
    offset[i] = detail::clamp_pose(static_cast<std::int64_t>(hand_pos_m(a).raw()) - rail.mean_m(a).raw());
    minus_offset[i] = fixed_detail::saturate(-static_cast<std::int64_t>(offset[i]));
    hand_vel[i] = hand_vel_mps(a).raw();
  }
  const Vec3<Scalar> pull = detail::gains_times(params.stiffness_n_per_m, offset, params.damping_ns_per_m, hand_vel);
  const Scalar numerator = dot<kScalarFracBits>(jac, pull);
  const Scalar denominator =
      dot<kScalarFracBits>(jac, mat_vec<kScalarFracBits>(params.damping_ns_per_m, jac)) +
      params.phase_regularisation_ns;
  std::int64_t rate = 0;  // Q.18 [1/s]
  if (denominator.raw() > 0) {
    rate = fixed_fn::divide_by(numerator.raw(), kScalarFracBits,
                               fixed_fn::reciprocal_u64(static_cast<std::uint64_t>(denominator.raw())),
                               kScalarFracBits, kScalarFracBits);
  }
  const std::int64_t max_rate = params.max_phase_rate_per_s.raw();
  rate = rate > max_rate ? max_rate : (rate < -max_rate ? -max_rate : rate);
  // Keep s + rate/f in [0, 1]: rate ∈ [−s·f, (1 − s)·f] (s in Q.30, the bounds rounded
  // into the rate's Q.F; the new phase is clamped below for that last half LSB).
  const auto hz = static_cast<std::int64_t>(params.tick_rate_hz);
  const std::int64_t s = phase.raw();
  constexpr std::int64_t kOne = std::int64_t{1} << kUnitFracBits;
  constexpr int kDown = kUnitFracBits - kScalarFracBits;
  const std::int64_t lo = -fixed_detail::round_shift(s * hz, kDown);
  const std::int64_t hi = fixed_detail::round_shift((kOne - s) * hz, kDown);
  rate = rate < lo ? lo : (rate > hi ? hi : rate);

  CartStep out;
  // s + rate/f in Q.30.
  std::int64_t next = s + detail::divide_by_rate(rate, params.tick_rate_hz);
  next = next < 0 ? 0 : (next > kOne ? kOne : next);
  out.next_phase = Unit::from_wide(next);
  out.phase_rate_per_s = Scalar::from_wide(rate);
  // ẋ_vm = J ṡ (eq. 2) in Pose, then F = K(μ − x) + B(ẋ_vm − ẋ_r) (eq. 7).
  std::array<std::int32_t, 3> relative_vel{};
  for (int a = 0; a < 3; ++a) {
    const auto i = static_cast<std::size_t>(a);
    const std::int32_t cart_vel = detail::clamp_pose(
        round_shift(mul_wide(jac(a).raw(), out.phase_rate_per_s.raw()), 2 * kScalarFracBits - kPoseFracBits));
    relative_vel[i] = detail::clamp_pose(static_cast<std::int64_t>(cart_vel) - hand_vel[i]);
  }
  out.force_n = detail::gains_times(params.stiffness_n_per_m, minus_offset, params.damping_ns_per_m, relative_vel);
  return out;
}

// Scales F down to |F| = cap along its direction; the scale is rounded down so the
// result never exceeds the cap.
inline Vec3<Scalar> cap_force(const Vec3<Scalar>& force_n, Scalar cap_n, TickFaults& faults) noexcept {
  std::uint64_t norm_sq = 0;  // Q.36; each square < 2^62, the sum < 2^64
  for (int a = 0; a < 3; ++a) {
    const auto v = static_cast<std::int64_t>(force_n(a).raw());
    norm_sq += static_cast<std::uint64_t>(v * v);
  }
  const auto cap = static_cast<std::uint64_t>(cap_n.raw() > 0 ? cap_n.raw() : 0);
  if (!(cap * cap < norm_sq)) return force_n;
  faults.set(TickFault::force_capped);
  // |F| in Q.18 from the Q.36 sum (halved first so isqrt's input stays below 2^62).
  const std::uint64_t norm = static_cast<std::uint64_t>(fixed_fn::isqrt(norm_sq >> 2)) << 1;
  // norm + 4 ≥ |F| + 2 > |F|·(1 + 2^−28): with the reciprocal's error the scale stays
  // below cap/|F|, so every component shrinks and |F_out| ≤ cap exactly.
  const fixed_fn::Reciprocal inv = fixed_fn::reciprocal_u64(norm + 4);
  // scale = cap/|F| in Q.30, truncated.
  const std::uint64_t scale = (cap * inv.y) >> (inv.shift - 30);
  Vec3<Scalar> out;
  for (int a = 0; a < 3; ++a) {
    const auto v = static_cast<std::int64_t>(force_n(a).raw());
    const std::int64_t mag = static_cast<std::int64_t>((static_cast<std::uint64_t>(v < 0 ? -v : v) * scale) >> 30);
    out(a) = Scalar::from_wide(v < 0 ? -mag : mag);
  }
  return out;
}

}  // namespace pvg::fixed
