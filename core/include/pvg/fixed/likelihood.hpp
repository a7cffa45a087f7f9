// A guide's likelihood at the hand (Mahalanobis distance d² and log|Σ_vm|) and the
// blending weights of eq. 13–15, in fixed point. The Cholesky factor is taken in the
// guide's own length unit (Unit, Q1.30) with normalised 64-bit divisions; d² and the
// log-determinants are 64-bit Q.32, so a hand metres from a millimetre-wide guide still
// has an exact ordering of the guides (no saturated ties) in hard mode.
#pragma once

#include <array>
#include <cstdint>
#include <limits>

#include "pvg/fixed/gmr.hpp"
#include "pvg/guide/mode.hpp"

namespace pvg::fixed {

struct Likelihood {
  std::int64_t mahalanobis_sq_q32 = 0;  // (x_r − μ)ᵀ Σ⁻¹ (x_r − μ), Q.32
  std::int64_t log_det_q32 = 0;         // log |Σ_vm| (Σ in m²), Q.32
  bool valid = false;                   // false: Σ_vm not positive definite; weight 0
};

namespace detail {
inline constexpr std::int64_t kLn2Q32 = 2977044472;  // ln 2 · 2^32

// One Cholesky pivot: L_ii = √d in Q.30 and its reciprocal; false if d ≤ 0.
inline bool pivot(std::int64_t d_q30, std::int64_t& l_q30, fixed_fn::Reciprocal& inv) noexcept {
  if (d_q30 <= 0) return false;
  l_q30 = fixed_fn::isqrt(static_cast<std::uint64_t>(d_q30) << 30);
  if (l_q30 <= 0) return false;
  inv = fixed_fn::reciprocal_u64(static_cast<std::uint64_t>(l_q30));
  return true;
}
// The top 32 bits of v > 0 (truncated), adding the bits dropped to `exponent`.
inline std::uint32_t normalise(std::uint64_t v, int& exponent) noexcept {
  const int drop = 64 - __builtin_clzll(v) - 32;
  if (drop <= 0) return static_cast<std::uint32_t>(v);
  exponent += drop;
  return static_cast<std::uint32_t>(v >> drop);
}
// y² in Q.32 for y in Q.20 (|y| < 2^33): exact rounding below 2048, then from y/16.
inline std::int64_t square_q32(std::int64_t y) noexcept {
  const std::int64_t m = y < 0 ? -y : y;
  if (m < (std::int64_t{1} << 31)) return fixed_detail::round_shift(m * m, 8);
  const std::int64_t h = (m + 8) >> 4;
  return h * h;
}
}  // namespace detail

// y = L⁻¹ (x − μ) in guide units, |y|² = d². y is kept in Q.20 (64-bit): with |x − μ| ≤ 4 m
// and Σ ≥ floor ≥ 1e−6 m², |y| ≤ 4000, so d² never saturates and hard mode orders guides
// correctly however far the hand is.
inline Likelihood likelihood(const Rail& rail, const Vec3<Pose>& hand_m) noexcept {
  using fixed_detail::round_shift;
  const auto a = [&](int r, int c) { return static_cast<std::int64_t>(rail.cov_scaled(r, c).raw()); };
  std::int64_t l00 = 0, l11 = 0, l22 = 0;
  fixed_fn::Reciprocal inv0{}, inv1{}, inv2{};
  if (!detail::pivot(a(0, 0), l00, inv0)) return {};
  const std::int64_t l10 = fixed_fn::divide_by(a(1, 0), 30, inv0, 30, 30);
  const std::int64_t l20 = fixed_fn::divide_by(a(2, 0), 30, inv0, 30, 30);
  if (!detail::pivot(a(1, 1) - round_shift(l10 * l10, 30), l11, inv1)) return {};
  const std::int64_t l21 = fixed_fn::divide_by(a(2, 1) - round_shift(l20 * l10, 30), 30, inv1, 30, 30);
  if (!detail::pivot(a(2, 2) - round_shift(l20 * l20, 30) - round_shift(l21 * l21, 30), l22, inv2)) return {};

  // r = x − μ in guide units, Q.40 (|r| clamped to 4 m: beyond, d is saturated anyway).
  const int k = rail.cov_scale;
  std::array<std::int64_t, 3> r{};
  constexpr std::int64_t kFourMetres = std::int64_t{4} << kPoseFracBits;
  for (int i = 0; i < 3; ++i) {
    std::int64_t d = static_cast<std::int64_t>(hand_m(i).raw()) - rail.mean_m(i).raw();
    d = d > kFourMetres ? kFourMetres : (d < -kFourMetres ? -kFourMetres : d);
    r[static_cast<std::size_t>(i)] = d << (40 - kPoseFracBits + k);
  }
  const std::int64_t y0 = fixed_fn::divide_by(r[0], 40, inv0, 30, 20);
  const std::int64_t y1 = fixed_fn::divide_by(r[1] - round_shift(l10 * y0, 10), 40, inv1, 30, 20);
  const std::int64_t y2 =
      fixed_fn::divide_by(r[2] - round_shift(l20 * y0, 10) - round_shift(l21 * y1, 10), 40, inv2, 30, 20);

  Likelihood out;
  out.mahalanobis_sq_q32 = detail::square_q32(y0) + detail::square_q32(y1) + detail::square_q32(y2);
  // log|Σ| = 2 log(L00 L11 L22) − 6 k ln 2 (L in guide units 2^−k m), with one log of
  // the product kept as a 32-bit mantissa and a power of two (each truncation to 32
  // significant bits moves the log by < 2^−31, i.e. 2 LSB of Q.32).
  int exponent = 0;  // the product is mantissa · 2^(exponent − 90)
  std::uint32_t mantissa = detail::normalise(static_cast<std::uint64_t>(l00) * static_cast<std::uint64_t>(l11), exponent);
  mantissa = detail::normalise(static_cast<std::uint64_t>(mantissa) * static_cast<std::uint64_t>(l22), exponent);
  const std::int64_t log_l = fixed_fn::log_q32(mantissa, 0) + (exponent - 90) * detail::kLn2Q32;
  out.log_det_q32 = 2 * log_l - 6 * k * detail::kLn2Q32;
  out.valid = true;
  return out;
}

// Weights by mode, as blend_weights() in pvg/guide/blend.hpp: p_n is a softmax of
// log g_n = −½(d²_n + log|Σ_n|) (eq. 13), soft mode multiplies by h_n = exp(−½ d²_n).
template <int MaxGuides>
std::array<Scalar, MaxGuides> blend_weights(const std::array<Likelihood, MaxGuides>& lik, int guide_count,
                                            GuideMode mode) noexcept {
  using fixed_detail::round_shift;
  std::array<Scalar, MaxGuides> w{};
  if (mode == GuideMode::zero) return w;
  std::array<std::int64_t, MaxGuides> log_g{};
  std::int64_t log_g_max = std::numeric_limits<std::int64_t>::min();
  bool any_valid = false;
  for (int n = 0; n < guide_count; ++n) {
    const auto i = static_cast<std::size_t>(n);
    if (!lik[i].valid) continue;
    log_g[i] = -round_shift(lik[i].mahalanobis_sq_q32 + lik[i].log_det_q32, 1);
    if (log_g[i] > log_g_max) log_g_max = log_g[i];
    any_valid = true;
  }
  if (!any_valid) return w;
  std::array<std::int64_t, MaxGuides> p{};  // Q.30
  std::int64_t sum = 0;
  for (int n = 0; n < guide_count; ++n) {
    const auto i = static_cast<std::size_t>(n);
    if (!lik[i].valid) continue;
    p[i] = fixed_fn::exp_q30(log_g[i] - log_g_max);
    sum += p[i];
  }
  const fixed_fn::Reciprocal inv_sum = fixed_fn::reciprocal_u64(static_cast<std::uint64_t>(sum));
  for (int n = 0; n < guide_count; ++n) {
    const auto i = static_cast<std::size_t>(n);
    if (!lik[i].valid) continue;
    std::int64_t v = static_cast<std::int64_t>((static_cast<std::uint64_t>(p[i]) * inv_sum.y +
                                                (std::uint64_t{1} << (inv_sum.shift - 31))) >>
                                               (inv_sum.shift - 30));  // p_n, Q.30
    if (mode == GuideMode::soft) {
      v = round_shift(v * fixed_fn::exp_q30(-round_shift(lik[i].mahalanobis_sq_q32, 1)), 30);  // h_n
    }
    w[i] = Scalar::from_raw(fixed_detail::shift_to_raw(v, kUnitFracBits - kScalarFracBits));
  }
  return w;
}

}  // namespace pvg::fixed
