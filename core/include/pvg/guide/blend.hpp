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
  S log_det_cov{};     // log |Σ_vm|
  bool valid = false;  // false: Σ_vm not positive definite; weight forced to 0
};

template <typename S, int MaxGuides>
std::array<S, MaxGuides> blend_weights(const std::array<GuideLikelihood<S>, MaxGuides>& lik,
                                       int guide_count, GuideMode mode) noexcept {
  std::array<S, MaxGuides> w{};
  if (mode == GuideMode::zero) return w;

  // log g_n up to the common constant −(3/2) log 2π, which cancels in eq. 13.
  std::array<S, MaxGuides> log_g{};
  S log_g_max = math::Math<S>::lowest();
  bool any_valid = false;
  for (int n = 0; n < guide_count; ++n) {
    const auto i = static_cast<std::size_t>(n);
    if (!lik[i].valid) continue;
    log_g[i] = -math::cst<S>(0.5) * (lik[i].mahalanobis_sq + lik[i].log_det_cov);
    log_g_max = any_valid ? math::max(log_g_max, log_g[i]) : log_g[i];
    any_valid = true;
  }
  if (!any_valid) return w;

  S sum = S(0);
  for (int n = 0; n < guide_count; ++n) {
    const auto i = static_cast<std::size_t>(n);
    if (!lik[i].valid) continue;
    w[i] = math::exp_nonpositive(log_g[i] - log_g_max);
    sum += w[i];
  }
  const S inv_sum = math::reciprocal(sum);  // ≥ 1 term equals exp(0)
  for (int n = 0; n < guide_count; ++n) {
    const auto i = static_cast<std::size_t>(n);
    if (!lik[i].valid) continue;
    w[i] *= inv_sum;  // p_n, eq. 13
    if (mode == GuideMode::soft) {
      w[i] *= math::exp_nonpositive(-math::cst<S>(0.5) * lik[i].mahalanobis_sq);  // h_n, eq. 15; d² ≥ 0
    }
  }
  return w;
}

}  // namespace pvg
