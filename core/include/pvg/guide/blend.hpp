// Weights of the guides' forces by mode (section IV-B), from each guide's
// Mahalanobis distance d²_n and log-determinant of Σ_vm at the hand. All in the log
// domain: p_n (eq. 13) is a softmax of log g_n, the soft factor h_n = exp(−½ d²_n).
// Far from every guide, hard mode still picks the nearest one and soft mode gives
// weights that are exactly zero.
#pragma once

#include <array>

#include "pvg/guide/mode.hpp"
#include "pvg/math/scalar.hpp"

namespace pvg {

template <typename S>
struct GuideLikelihood {
  S mahalanobis_sq{};  // (x_r − μ)ᵀ Σ⁻¹ (x_r − μ)
  S sqrt_det_cov{};    // √|Σ_vm| = L₀₀L₁₁L₂₂ [m³]; blend_weights takes log|Σ_vm| = 2 log of it
  bool valid = false;  // false: Σ_vm not positive definite; weight forced to 0
};

template <typename S, int MaxGuides>
std::array<S, MaxGuides> blend_weights(const std::array<GuideLikelihood<S>, MaxGuides>& lik,
                                       int guide_count, GuideMode mode) noexcept {
  std::array<S, MaxGuides> w{};
  if (mode == GuideMode::zero) return w;

  // log g_n up to the common constant −(3/2) log 2π, which cancels in eq. 13. The valid
  // guides' indices are kept in order, so that the exps below run in pairs (two
  // independent evaluations interleave: math::exp_nonpositive_pair) and every sum still
  // adds in guide order.
  std::array<S, MaxGuides> log_g{};
  std::array<int, MaxGuides> valid{};
  int valid_count = 0;
  for (int n = 0; n < guide_count; ++n) {
    if (lik[static_cast<std::size_t>(n)].valid) valid[static_cast<std::size_t>(valid_count++)] = n;
  }
  if (valid_count == 0) return w;
  const auto at = [&](int k) { return static_cast<std::size_t>(valid[static_cast<std::size_t>(k)]); };
  // log g_n = −½ (d²_n + log|Σ_vm|) with log|Σ_vm| = 2 log √|Σ_vm|, the logs in pairs.
  const auto log_g_of = [&](std::size_t i, S log_sqrt_det) {
    return -math::cst<S>(0.5) * (lik[i].mahalanobis_sq + math::cst<S>(2.0) * log_sqrt_det);
  };
  int k = 0;
  for (; k + 1 < valid_count; k += 2) {
    S l0, l1;
    math::log_pair(lik[at(k)].sqrt_det_cov, lik[at(k + 1)].sqrt_det_cov, l0, l1);
    log_g[at(k)] = log_g_of(at(k), l0);
    log_g[at(k + 1)] = log_g_of(at(k + 1), l1);
  }
  if (k < valid_count) log_g[at(k)] = log_g_of(at(k), math::log(lik[at(k)].sqrt_det_cov));
  S log_g_max = log_g[at(0)];
  for (k = 1; k < valid_count; ++k) log_g_max = math::max(log_g_max, log_g[at(k)]);

  S sum = S(0);
  for (k = 0; k + 1 < valid_count; k += 2) {
    const std::size_t i0 = at(k), i1 = at(k + 1);
    math::exp_nonpositive_pair(log_g[i0] - log_g_max, log_g[i1] - log_g_max, w[i0], w[i1]);
    sum += w[i0];
    sum += w[i1];
  }
  if (k < valid_count) {
    w[at(k)] = math::exp_nonpositive(log_g[at(k)] - log_g_max);
    sum += w[at(k)];
  }
  const S inv_sum = math::reciprocal(sum);  // ≥ 1 term equals exp(0)
  if (mode != GuideMode::soft) {
    for (k = 0; k < valid_count; ++k) w[at(k)] *= inv_sum;  // p_n, eq. 13
    return w;
  }
  // Soft: p_n h_n with h_n = exp(−½ d²_n) (eq. 15; d² ≥ 0), the exps in pairs.
  for (k = 0; k + 1 < valid_count; k += 2) {
    const std::size_t i0 = at(k), i1 = at(k + 1);
    S h0, h1;
    math::exp_nonpositive_pair(-math::cst<S>(0.5) * lik[i0].mahalanobis_sq, -math::cst<S>(0.5) * lik[i1].mahalanobis_sq,
                               h0, h1);
    w[i0] = (w[i0] * inv_sum) * h0;
    w[i1] = (w[i1] * inv_sum) * h1;
  }
  if (k < valid_count) {
    const std::size_t i = at(k);
    w[i] = (w[i] * inv_sum) * math::exp_nonpositive(-math::cst<S>(0.5) * lik[i].mahalanobis_sq);
  }
  return w;
}

}  // namespace pvg
