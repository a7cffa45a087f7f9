// GMR at one phase value in fixed point: the same equations as pvg/gmr/evaluate.hpp
// (eq. 18–20), evaluated in the formats of formats.hpp:
//   log w_e = log π_e + log-normaliser − ½ (s − μ_S)² / σ_S²   64-bit Q.32, never saturates
//   β_e = exp(log w_e − max) / Σ ...                            Q.30 (exp ≤ 2 LSB)
//   μ_vm = Σ β_e (μ_X + a_e (s − μ_S))                          64-bit sum → Pose
//   J_vm = Σ β_e (γ_e (local_e − μ_vm) + a_e)                   (the same as Σ dβ_e/ds local_e
//          + β_e a_e, since Σ dβ_e/ds = 0; it avoids cancelling two large sums)
//   Σ_vm + floor·I = Σ β_e² C_e + floor·I                       64-bit sum → Unit, guide units
#pragma once

#include <array>
#include <cstdint>
#include <limits>

#include "pvg/fixed/model.hpp"
#include "pvg/math/fixed_functions.hpp"

namespace pvg::fixed {

namespace detail {
// round(a·b / 2^shift) for a < 2^62, b < 2^31, 32 < shift < 96 (96-bit product from two
// 32×32 multiplies; the dropped low bits move the result by less than 2^(32 − shift)).
inline std::uint64_t mul_shift_round(std::uint64_t a, std::uint32_t b, int shift) noexcept {
  const std::uint64_t hi = (a >> 32) * b;
  const std::uint64_t lo = (a & 0xFFFFFFFFu) * b;
  const std::uint64_t top = hi + (lo >> 32);  // a·b / 2^32, truncated
  const int s = shift - 32;
  return s >= 64 ? 0 : (top + (std::uint64_t{1} << (s - 1))) >> s;
}
}  // namespace detail

struct Rail {
  Vec3<Pose> mean_m{Vec3<Pose>::Zero()};         // μ_vm(s) [m]
  Vec3<Scalar> d_mean_ds{Vec3<Scalar>::Zero()};  // J_vm(s) [m/phase]
  Mat3<Unit> cov_scaled{Mat3<Unit>::Zero()};     // (Σ_vm(s) + floor·I) · 4^cov_scale
  int cov_scale = 0;                              // lengths in units of 2^−cov_scale m
};

template <int MaxGaussians>
Rail evaluate_rail(const GuideModel<MaxGaussians>& model, Unit phase, std::int64_t cov_floor_q60) noexcept {
  using fixed_detail::round_shift;
  const int n = model.count;

  std::array<std::int64_t, MaxGaussians> log_w;  // Q.32; written for e < n before use
  std::array<std::int32_t, MaxGaussians> ds;     // s − μ_S, Q.30 (|ds| ≤ 1.5 for s ∈ [0, 1])
  std::int64_t log_w_max = std::numeric_limits<std::int64_t>::min();
  for (int e = 0; e < n; ++e) {
    const auto i = static_cast<std::size_t>(e);
    const Gaussian& g = model.components[i];
    ds[i] = sub_sat32(phase.raw(), g.mean_s.raw());  // |ds| < 2^31
    // ½ ds² / σ_S² = ½ ds² · m · 2^e from the exact ds² (Q.60) and m (Q.30): Q.90 → Q.32,
    // the extra bit is the ½. (Rounding ds² to Q.30 first would cost 2^−31 · 1/σ_S².)
    const auto ds2_q60 = static_cast<std::uint64_t>(static_cast<std::int64_t>(ds[i]) * ds[i]);
    const auto half_q32 = static_cast<std::int64_t>(detail::mul_shift_round(
        ds2_q60, static_cast<std::uint32_t>(g.inv_var_mantissa.raw()), 90 - 32 + 1 - g.inv_var_exponent));
    log_w[i] = (static_cast<std::int64_t>(g.log_coef.raw()) << (32 - kPoseFracBits)) - half_q32;
    if (log_w[i] > log_w_max) log_w_max = log_w[i];
  }

  // β_e = exp(log w_e − max) / Σ: every exp argument is ≤ 0, the largest term is 2^30,
  // so each β_e fits 32 bits and every product below is one 32×32 → 64 multiply.
  std::array<std::int32_t, MaxGaussians> beta;  // Q.30; written for e < n before use
  std::int64_t sum = 0;
  for (int e = 0; e < n; ++e) {
    const auto i = static_cast<std::size_t>(e);
    beta[i] = fixed_fn::exp_q30(log_w[i] - log_w_max);
    sum += beta[i];
  }
  const fixed_fn::Reciprocal inv_sum = fixed_fn::reciprocal_u64(static_cast<std::uint64_t>(sum));
  // R = 2^62 / Σ (Σ ∈ [2^30, 2^34), so R ∈ (2^28, 2^32]; 2^32 itself is held at 2^32 − 1,
  // which still rounds β = 2^30 exactly): then β_e = e_e · R / 2^32, one UMULL's high word.
  const int up = 62 - inv_sum.shift;  // in [−2, 1]
  std::uint64_t r_wide = up >= 0 ? inv_sum.y << up : (inv_sum.y + (std::uint64_t{1} << (-up - 1))) >> -up;
  if (r_wide > 0xFFFFFFFFu) r_wide = 0xFFFFFFFFu;
  const auto inv_sum_q62 = static_cast<std::uint32_t>(r_wide);

  // β_e normalised, the conditional means (local_e = μ_X + a_e (s − μ_S), within Pose by
  // the model's bounds) and μ_vm.
  std::array<Vec3<Pose>, MaxGaussians> local;  // written for e < n before use
  std::array<std::int64_t, 3> mean_acc{};   // Σ β local, Q.56
  std::array<std::int64_t, 3> slope_acc{};  // Σ β a (the J_vm term of the slopes), Q.56 (< 2^61)
  for (int e = 0; e < n; ++e) {
    const auto i = static_cast<std::size_t>(e);
    const Gaussian& g = model.components[i];
    beta[i] = static_cast<std::int32_t>(
        (static_cast<std::uint64_t>(static_cast<std::uint32_t>(beta[i])) * inv_sum_q62 + (std::uint64_t{1} << 31)) >> 32);
    for (int a = 0; a < 3; ++a) {
      // a_e (s − μ_S) rounded half up (a tie is one product in 2^30; two instructions less
      // than round_shift's ties away from zero).
      // a_e (s − μ_S) rounded half up; |a_e| ≤ 16 m/phase (check_model) and |ds| < 2^31
      // keep it below 2^31, so its low word is the value.
      const auto moved = static_cast<std::int32_t>(
          (mul_wide(g.slope(a).raw(), ds[i]) + (std::int64_t{1} << (kUnitFracBits - 1))) >> kUnitFracBits);
      local[i](a) = Pose::from_raw(add_sat32(g.mean_x(a).raw(), moved));
      mac_wide(mean_acc[static_cast<std::size_t>(a)], beta[i], local[i](a).raw());
      mac_wide(slope_acc[static_cast<std::size_t>(a)], beta[i], g.slope(a).raw());
    }
  }
  Rail out;
  for (int a = 0; a < 3; ++a) {
    out.mean_m(a) = Pose::from_raw(fixed_detail::shift_to_raw(mean_acc[static_cast<std::size_t>(a)], 30));
  }

  // J_vm = Σ β_e (γ_e (local_e − μ) + a_e), γ_e = −(s − μ_S)/σ_S² (|γ| < 1.5 · 2^15), and
  // Σ β_e² C_e in Q.60 of the model's guide unit.
  std::array<std::int64_t, 3> jac_acc{};  // Σ β γ (local − μ), Q.40
  std::array<std::int32_t, 3> mean_half{};  // μ_vm in Q.25
  for (int a = 0; a < 3; ++a) mean_half[static_cast<std::size_t>(a)] = out.mean_m(a).raw() >> 1;
  std::array<std::int64_t, 9> cov_acc{};
  for (int e = 0; e < n; ++e) {
    const auto i = static_cast<std::size_t>(e);
    const Gaussian& g = model.components[i];
    const std::int64_t gamma_q16 =
        -round_half_up(mul_wide(ds[i], g.inv_var_mantissa.raw()), 60 - 16 - g.inv_var_exponent);
    // β γ in Q.15: |β γ| ≤ 1.5 · 2^15 fits 32 bits (saturated for safety); its rounding
    // moves J_vm by < 2^−16 m/phase per metre of local_e − μ.
    const std::int32_t beta_gamma_q15 = fixed_detail::saturate(round_half_up(beta[i] * gamma_q16, 31));
    // Summed exactly in Q.40: Σ β|γ| ≤ max |γ| < 1.5 · 2^15 and |local_e − μ| < 64 m keep
    // the sum below 1.5 · 2^61.
    for (int a = 0; a < 3; ++a) {
      // local_e − μ in Q.25, from the halves (each within ±32 m, so no overflow).
      const std::int32_t offset_q25 = (local[i](a).raw() >> 1) - mean_half[static_cast<std::size_t>(a)];
      mac_wide(jac_acc[static_cast<std::size_t>(a)], beta_gamma_q15, offset_q25);
    }
  }
  // A pass of its own: with the J_vm sums in the same loop the twelve accumulators spill.
  for (int e = 0; e < n; ++e) {
    const auto i = static_cast<std::size_t>(e);
    const auto b2 = static_cast<std::int32_t>(round_half_up(mul_wide(beta[i], beta[i]), 30));  // ≤ 2^30
    const std::array<Unit, 6>& c = model.components[i].cond_cov;
    for (int r = 0; r < 3; ++r) {
      for (int k = r; k < 3; ++k) mac_wide(cov_acc[static_cast<std::size_t>(3 * r + k)], b2, c[upper_index(r, k)].raw());
    }
  }
  for (int a = 0; a < 3; ++a) {
    const auto ai = static_cast<std::size_t>(a);
    const std::int64_t jac_q36 = round_half_up(jac_acc[ai], 4) + round_half_up(slope_acc[ai], 20);  // each < 2^58
    out.d_mean_ds(a) = Scalar::from_raw(fixed_detail::shift_to_raw(jac_q36, 36 - kScalarFracBits));
  }

  // A floor large against the guide's covariances moves both to a coarser unit (2^−k m
  // with floor·4^k ≤ ½), so nothing overflows; the sum is then dominated by the floor
  // and keeps its relative precision.
  const int floor_msb = 63 - __builtin_clzll(static_cast<std::uint64_t>(cov_floor_q60));
  const int k_floor = (58 - floor_msb) / 2;
  const int k = model.cov_scale < k_floor ? model.cov_scale : k_floor;
  const int coarser = 2 * (model.cov_scale - k);
  const std::int64_t floor_scaled = cov_floor_q60 << (2 * k);
  out.cov_scale = k;
  for (int r = 0; r < 3; ++r) {
    for (int c = r; c < 3; ++c) {
      std::int64_t v = round_shift(cov_acc[static_cast<std::size_t>(3 * r + c)], coarser);
      if (r == c) v += floor_scaled;
      out.cov_scaled(r, c) = Unit::from_raw(fixed_detail::shift_to_raw(v, 60 - kUnitFracBits));
      out.cov_scaled(c, r) = out.cov_scaled(r, c);
    }
  }
  return out;
}

}  // namespace pvg::fixed
