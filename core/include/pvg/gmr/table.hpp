// A guide's GMM in the form the tick reads (gmr/evaluate.hpp): 15 scalars per Gaussian
// instead of the model's 19 (gmr/model.hpp), so that the engine's copy of every guide is
// 60 B per Gaussian in float, and each evaluation loads 4 values less per Gaussian.
//   - log π_e and the log-normaliser −½log(2πσ_S²) are summed once, here: the tick adds
//     them first in the same order, so the sum is the same value it computed each time;
//   - C_e is symmetric, so its upper triangle is kept (6 of 9 values).
// Built once per guide when the engine takes it (add_guide, a hot swap's load); never on
// the tick path.
#pragma once

#include <array>

#include "pvg/gmr/model.hpp"

namespace pvg {

template <typename S>
struct GmrTerm {
  S log_weight{};  // log π_e − ½ log(2π σ_S²): the log-weight at s = μ_S
  S mean_s{};      // μ_S [phase]
  S inv_var_s{};   // 1/σ_S² [1/phase²]
  Vec3<S> mean_x{Vec3<S>::Zero()};  // μ_X [m]
  Vec3<S> slope{Vec3<S>::Zero()};   // a_e = Σ_XS / σ_S² [m/phase]
  // C_e's upper triangle [m²]: xx, xy, xz, yy, yz, zz.
  std::array<S, 6> cond_cov{};
};

template <typename S, int MaxGaussians>
struct GmrTable {
  std::array<GmrTerm<S>, MaxGaussians> terms{};
  int count = 0;  // Gaussians in use, 1..MaxGaussians
};

// Index of C(i, j), i ≤ j, in GmrTerm::cond_cov.
constexpr std::size_t upper_index(int i, int j) noexcept {
  return static_cast<std::size_t>(i == 0 ? j : (i == 1 ? 2 + j : 5));
}

// Writes `model` into `out` in place (a table is ~1 KB in float: no temporary). A model
// whose C_e is not exactly symmetric keeps the mean of C(i, j) and C(j, i); an image's
// models are (the validator refuses any other), and the trainer's are by construction.
template <typename S, int MaxGaussians>
void compile_gmr(const GmrModel<S, MaxGaussians>& model, GmrTable<S, MaxGaussians>& out) noexcept {
  out.count = model.count;
  for (int e = 0; e < model.count && e < MaxGaussians; ++e) {
    const auto& g = model.components[static_cast<std::size_t>(e)];
    auto& t = out.terms[static_cast<std::size_t>(e)];
    t.log_weight = g.log_prior + g.log_norm_s;
    t.mean_s = g.mean_s;
    t.inv_var_s = g.inv_var_s;
    t.mean_x = g.mean_x;
    t.slope = g.slope;
    for (int i = 0; i < 3; ++i) {
      t.cond_cov[upper_index(i, i)] = g.cond_cov(i, i);
      for (int j = i + 1; j < 3; ++j) {
        const S a = g.cond_cov(i, j);
        const S b = g.cond_cov(j, i);
        t.cond_cov[upper_index(i, j)] = a == b ? a : math::cst<S>(0.5) * (a + b);
      }
    }
  }
}

template <typename S, int MaxGaussians>
GmrTable<S, MaxGaussians> compile_gmr(const GmrModel<S, MaxGaussians>& model) noexcept {
  GmrTable<S, MaxGaussians> out;
  compile_gmr(model, out);
  return out;
}

}  // namespace pvg
