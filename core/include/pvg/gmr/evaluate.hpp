// Gaussian mixture regression at one phase value: the cart's mean position
// (eq. 18), its analytic derivative J_vm = dμ/ds, and the covariance (eq. 20)
// plus an isotropic floor. The responsibilities β_e(s) (eq. 19) are computed in the
// log domain, so a phase far from every Gaussian still gives finite, normalised β.
#pragma once

#include "pvg/gmr/table.hpp"

namespace pvg {

template <typename S>
struct GmrSample {
  Vec3<S> mean{Vec3<S>::Zero()};       // μ_vm(s) [m]
  Vec3<S> d_mean_ds{Vec3<S>::Zero()};  // J_vm(s) [m/phase]
  Mat3<S> cov{Mat3<S>::Zero()};        // Σ_vm(s) + floor·I [m²]
};

template <typename S, int MaxGaussians>
GmrSample<S> evaluate_gmr(const GmrTable<S, MaxGaussians>& model, S s, S cov_floor_m2) noexcept {
  const int n = model.count;
  // Scratch arrays are left uninitialised (every entry below n is written before it is
  // read): zeroing them cost a memset each, ~190 instructions per guide on a Cortex-M4.
  std::array<S, MaxGaussians> log_w;
  std::array<S, MaxGaussians> gamma;  // γ_e = d log N_e / ds = −(s − μ_S)/σ_S²

  // lw_e = log π_e − ½ log(2πσ_S²) − ½(s − μ_S)²/σ_S², two Gaussians at a time with their
  // steps interleaved (each a chain of dependent multiplies, which an in-order FPU would
  // otherwise wait on), every value computed as alone and the maximum taken in order.
  S log_w_max = math::Math<S>::lowest();
  const S half = math::cst<S>(0.5);
  int first = 0;
  for (; first + 1 < n; first += 2) {
    const auto i0 = static_cast<std::size_t>(first), i1 = i0 + 1;
    const auto& g0 = model.terms[i0];
    const auto& g1 = model.terms[i1];
    const S ds0 = s - g0.mean_s;
    const S ds1 = s - g1.mean_s;
    const S h0 = half * ds0;
    const S h1 = half * ds1;
    gamma[i0] = -ds0 * g0.inv_var_s;
    gamma[i1] = -ds1 * g1.inv_var_s;
    const S q0 = h0 * ds0;
    const S q1 = h1 * ds1;
    const S t0 = q0 * g0.inv_var_s;
    const S t1 = q1 * g1.inv_var_s;
    const S lw0 = g0.log_weight - t0;
    const S lw1 = g1.log_weight - t1;
    log_w[i0] = lw0;
    log_w[i1] = lw1;
    log_w_max = math::max(log_w_max, lw0);
    log_w_max = math::max(log_w_max, lw1);
  }
  if (first < n) {
    const auto i = static_cast<std::size_t>(first);
    const auto& g = model.terms[i];
    const S ds = s - g.mean_s;
    const S lw = g.log_weight - half * ds * ds * g.inv_var_s;
    log_w[i] = lw;
    gamma[i] = -ds * g.inv_var_s;
    log_w_max = math::max(log_w_max, lw);
  }

  // β_e = exp(lw_e − max) / Σ exp(lw_l − max): every exp argument is ≤ 0.
  std::array<S, MaxGaussians> beta;
  S sum = S(0);
  int pair = 0;
  for (; pair + 1 < n; pair += 2) {  // in pairs: two independent evaluations interleave
    const auto idx = static_cast<std::size_t>(pair);
    S b0, b1;
    math::exp_nonpositive_pair(log_w[idx] - log_w_max, log_w[idx + 1] - log_w_max, b0, b1);
    beta[idx] = b0;
    beta[idx + 1] = b1;
    sum += b0;
    sum += b1;
  }
  if (pair < n) {
    const S b = math::exp_nonpositive(log_w[static_cast<std::size_t>(pair)] - log_w_max);
    beta[static_cast<std::size_t>(pair)] = b;
    sum += b;
  }
  const S inv_sum = math::reciprocal(sum);  // sum ≥ 1: the largest term is exp(0)
  S mean_gamma = S(0);
  for (int e = 0; e < n; ++e) {
    beta[static_cast<std::size_t>(e)] *= inv_sum;
    mean_gamma += beta[static_cast<std::size_t>(e)] * gamma[static_cast<std::size_t>(e)];
  }

  // Accumulate in locals, not in `out`: the compiler cannot rule out that `out` aliases
  // the model, and stored all 15 sums after every Gaussian (~290 instructions per guide).
  // Σ β² C is symmetric: its upper triangle is summed and mirrored.
  Vec3<S> mean = Vec3<S>::Zero();
  Vec3<S> d_mean_ds = Vec3<S>::Zero();
  std::array<S, 6> cov{};
  for (int e = 0; e < n; ++e) {
    const auto idx = static_cast<std::size_t>(e);
    const auto& g = model.terms[idx];
    const S b = beta[idx];
    const Vec3<S> local = g.mean_x + g.slope * (s - g.mean_s);  // conditional mean of e
    const S d_beta = b * (gamma[idx] - mean_gamma);              // dβ_e/ds
    mean += b * local;
    d_mean_ds += d_beta * local + b * g.slope;
    const S bb = b * b;
    for (std::size_t k = 0; k < cov.size(); ++k) cov[k] += bb * g.cond_cov[k];
  }
  GmrSample<S> out;
  out.mean = mean;
  out.d_mean_ds = d_mean_ds;
  for (int i = 0; i < 3; ++i) {
    out.cov(i, i) = cov[upper_index(i, i)] + cov_floor_m2;
    for (int j = i + 1; j < 3; ++j) out.cov(i, j) = out.cov(j, i) = cov[upper_index(i, j)];
  }
  return out;
}

// The same evaluation from the model's descriptive form (host tools, tests): compiled
// into a table first, so both forms give the same values bit for bit.
template <typename S, int MaxGaussians>
GmrSample<S> evaluate_gmr(const GmrModel<S, MaxGaussians>& model, S s, S cov_floor_m2) noexcept {
  GmrTable<S, MaxGaussians> table;
  compile_gmr(model, table);
  return evaluate_gmr(table, s, cov_floor_m2);
}

}  // namespace pvg
