// Data makers shared by the training tests and benchmarks: samples of a known GMM,
// random walks, and demonstrations of synthetic tasks.
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/QR>
#include <vector>

#include "pvg/host/gmm.hpp"
#include "pvg/host/train/dtw.hpp"
#include "pvg/host/train/gmm_em.hpp"
#include "pvg/host/train/random.hpp"

namespace pvg::test {

using host::Gaussian4;
using host::Gmm4;
using host::train::Points4;
using host::train::Rng;
using host::train::Series;

inline Eigen::Matrix4d random_rotation(Rng& rng) {
  Eigen::Matrix4d a;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) a(r, c) = rng.normal();
  return Eigen::HouseholderQR<Eigen::Matrix4d>(a).householderQ();
}

// `count` well-separated Gaussians: means on the axes at `spacing` (the first at the
// origin), random orientations, variances in [0.3, 1.2], unequal priors.
inline Gmm4 known_gmm(int count, double spacing, Rng& rng) {
  Gmm4 g;
  double total = 0;
  for (int e = 0; e < count; ++e) {
    Gaussian4 c;
    c.mean = Eigen::Vector4d::Zero();
    if (e > 0) c.mean((e - 1) % 4) = spacing * (1 + (e - 1) / 4);
    if (e > 4) c.mean(e % 4) = spacing;
    const Eigen::Matrix4d q = random_rotation(rng);
    Eigen::Vector4d v;
    for (int d = 0; d < 4; ++d) v(d) = rng.uniform(0.3, 1.2);
    c.covariance = q * v.asDiagonal() * q.transpose();
    c.covariance = 0.5 * (c.covariance + c.covariance.transpose()).eval();
    c.prior = 1.0 + 0.5 * e;
    total += c.prior;
    g.components.push_back(c);
  }
  for (auto& c : g.components) c.prior /= total;
  return g;
}

inline Points4 sample_gmm(const Gmm4& g, std::size_t n, Rng& rng) {
  std::vector<Eigen::Matrix4d> chol;
  for (const auto& c : g.components) chol.push_back(Eigen::LLT<Eigen::Matrix4d>(c.covariance).matrixL());
  Points4 out;
  out.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    double u = rng.uniform();
    std::size_t e = 0;
    while (e + 1 < g.components.size() && u >= g.components[e].prior) u -= g.components[e++].prior;
    const Eigen::Vector4d z(rng.normal(), rng.normal(), rng.normal(), rng.normal());
    out.push_back(g.components[e].mean + chol[e] * z);
  }
  return out;
}

// 3-D random walk with unit-variance steps, as the DTW peers were measured on.
inline Series random_walk(std::size_t n, Rng& rng) {
  Series s(n);
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  for (auto& x : s) {
    p += Eigen::Vector3d(rng.normal(), rng.normal(), rng.normal());
    x = p;
  }
  return s;
}

}  // namespace pvg::test
