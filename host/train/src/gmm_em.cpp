#include "pvg/host/train/gmm_em.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

#include "pvg/host/train/parallel.hpp"
#include "pvg/host/train/random.hpp"

namespace pvg::host::train {
namespace {

constexpr std::size_t kChunk = 2048;           // points per accumulation chunk (fixed: reproducible sums)
constexpr double kMinSoftCount = 1e-3;          // a Gaussian with less than this many points has died
constexpr int kMaxGaussiansEm = 64;
// A Gaussian whose log weight at a point is this far below the largest has a
// responsibility below 1e-16 there (the sum of weights is ≥ 1): below the rounding of
// the sums it would join, so it is neither exponentiated nor accumulated. On separated
// components this skips most of the work.
constexpr double kNegligibleLogWeight = -36.8;
const double kLog2Pi = std::log(2.0 * std::numbers::pi);

// A Gaussian in the form the E-step needs: L⁻¹ (lower triangle, row by row) with
// Σ = L Lᵀ, so the Mahalanobis term is |L⁻¹ (r − μ)|².
struct Prepared {
  double mean[4];
  double linv[10];
  double log_weight;  // log π − 2 log 2π − ½ log|Σ| − ½ tr(Λ Σ⁻¹) (the last with Λ = 0 for log L)
};

bool prepare(const Gaussian4& g, const Eigen::Vector4d& lambda, Prepared& p) {
  const Eigen::LLT<Eigen::Matrix4d> llt(g.covariance);
  if (llt.info() != Eigen::Success || !(g.prior > 0)) return false;
  const Eigen::Matrix4d l = llt.matrixL();
  if (!(l.diagonal().minCoeff() > 0)) return false;
  const Eigen::Matrix4d linv = l.triangularView<Eigen::Lower>().solve(Eigen::Matrix4d::Identity());
  if (!linv.allFinite()) return false;
  int k = 0;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c <= r; ++c) p.linv[k++] = linv(r, c);
  for (int d = 0; d < 4; ++d) p.mean[d] = g.mean(d);
  // (Σ⁻¹)_dd = Σ_k (L⁻¹)_kd²
  double trace = 0;
  for (int d = 0; d < 4; ++d) trace += lambda(d) * linv.col(d).squaredNorm();
  p.log_weight = std::log(g.prior) - 2.0 * kLog2Pi - l.diagonal().array().log().sum() - 0.5 * trace;
  return std::isfinite(p.log_weight);
}

// Sufficient statistics of one Gaussian over one chunk, about its current mean μ:
// soft count, Σ r·(x − μ), Σ r·(x − μ)(x − μ)ᵀ (upper triangle).
struct Stats {
  double n = 0;
  double s1[4] = {0, 0, 0, 0};
  double s2[10] = {0, 0, 0, 0, 0, 0, 0, 0, 0, 0};
};

struct ChunkResult {
  double log_likelihood = 0;
  std::vector<Stats> stats;
};

// Points go through in blocks, each Gaussian over the whole block at a time, so the
// Mahalanobis terms run as straight loops over points (vectorised). Every value and every
// sum is formed in the same order as one point at a time: the result does not depend on
// the block size.
constexpr std::size_t kBlock = 256;

void e_step_chunk(const Points4& x, std::size_t begin, std::size_t end, const std::vector<Prepared>& comps,
                  bool accumulate, ChunkResult& out) {
  const std::size_t e_count = comps.size();
  out.log_likelihood = 0;
  if (accumulate) out.stats.assign(e_count, Stats{});
  alignas(64) static thread_local double lw[kMaxGaussiansEm][kBlock];
  alignas(64) static thread_local double top[kBlock];
  alignas(64) static thread_local double inv[kBlock];
  for (std::size_t b = begin; b < end; b += kBlock) {
    const std::size_t n = std::min(kBlock, end - b);
    const Eigen::Vector4d* r = x.data() + b;
    for (std::size_t i = 0; i < n; ++i) top[i] = -std::numeric_limits<double>::infinity();
    for (std::size_t e = 0; e < e_count; ++e) {
      const Prepared& p = comps[e];
      // Locals, so the compiler knows no store below changes them.
      const double m0 = p.mean[0], m1 = p.mean[1], m2 = p.mean[2], m3 = p.mean[3];
      const double a0 = p.linv[0], a1 = p.linv[1], a2 = p.linv[2], a3 = p.linv[3], a4 = p.linv[4],
                   a5 = p.linv[5], a6 = p.linv[6], a7 = p.linv[7], a8 = p.linv[8], a9 = p.linv[9];
      const double log_weight = p.log_weight;
      const double* __restrict q = r->data();
      double* __restrict v = lw[e];
      double* __restrict t = top;
      for (std::size_t i = 0; i < n; ++i) {
        const double d0 = q[4 * i] - m0, d1 = q[4 * i + 1] - m1, d2 = q[4 * i + 2] - m2, d3 = q[4 * i + 3] - m3;
        const double y0 = a0 * d0;
        const double y1 = a1 * d0 + a2 * d1;
        const double y2 = a3 * d0 + a4 * d1 + a5 * d2;
        const double y3 = a6 * d0 + a7 * d1 + a8 * d2 + a9 * d3;
        const double value = log_weight - 0.5 * (y0 * y0 + y1 * y1 + y2 * y2 + y3 * y3);
        v[i] = value;
        t[i] = t[i] < value ? value : t[i];
      }
    }
    // exp(0) = 1 and log(1) = 0 exactly: the top Gaussian, and a point that only one
    // Gaussian explains, need neither call (the same bits, a third of the E-step's time).
    for (std::size_t i = 0; i < n; ++i) {
      double sum = 0;
      for (std::size_t e = 0; e < e_count; ++e) {
        const double rel = lw[e][i] - top[i];
        lw[e][i] = rel == 0.0 ? 1.0 : rel < kNegligibleLogWeight ? 0.0 : std::exp(rel);
        sum += lw[e][i];
      }
      out.log_likelihood += top[i] + (sum == 1.0 ? 0.0 : std::log(sum));
      inv[i] = 1.0 / sum;
    }
    if (!accumulate) continue;
    for (std::size_t e = 0; e < e_count; ++e) {
      const Prepared& p = comps[e];
      const double m0 = p.mean[0], m1 = p.mean[1], m2 = p.mean[2], m3 = p.mean[3];
      const double* __restrict q = r->data();
      const double* __restrict weight = lw[e];
      // The sums in registers, added in point order as before.
      Stats s = out.stats[e];
      double n_sum = s.n, s10 = s.s1[0], s11 = s.s1[1], s12 = s.s1[2], s13 = s.s1[3];
      double s20 = s.s2[0], s21 = s.s2[1], s22 = s.s2[2], s23 = s.s2[3], s24 = s.s2[4], s25 = s.s2[5],
             s26 = s.s2[6], s27 = s.s2[7], s28 = s.s2[8], s29 = s.s2[9];
      for (std::size_t i = 0; i < n; ++i) {
        const double w = weight[i] * inv[i];
        if (w == 0.0) continue;
        const double d0 = q[4 * i] - m0, d1 = q[4 * i + 1] - m1, d2 = q[4 * i + 2] - m2, d3 = q[4 * i + 3] - m3;
        n_sum += w;
        const double w0 = w * d0, w1 = w * d1, w2 = w * d2, w3 = w * d3;
        s10 += w0;
        s11 += w1;
        s12 += w2;
        s13 += w3;
        s20 += w0 * d0;
        s21 += w0 * d1;
        s22 += w0 * d2;
        s23 += w0 * d3;
        s24 += w1 * d1;
        s25 += w1 * d2;
        s26 += w1 * d3;
        s27 += w2 * d2;
        s28 += w2 * d3;
        s29 += w3 * d3;
      }
      s = Stats{n_sum, {s10, s11, s12, s13}, {s20, s21, s22, s23, s24, s25, s26, s27, s28, s29}};
      out.stats[e] = s;
    }
  }
}

// One pass over all points; chunk results are combined in chunk order, so the sums do
// not depend on how many threads ran the chunks.
double e_step(const Points4& x, const std::vector<Prepared>& comps, bool accumulate, int threads,
              std::vector<Stats>* total) {
  const std::size_t chunks = (x.size() + kChunk - 1) / kChunk;
  std::vector<ChunkResult> local(chunks);
  parallel_for(chunks, threads, [&](std::size_t c) {
    e_step_chunk(x, c * kChunk, std::min(x.size(), (c + 1) * kChunk), comps, accumulate, local[c]);
  });
  double ll = 0;
  if (accumulate) total->assign(comps.size(), Stats{});
  for (const ChunkResult& r : local) {
    ll += r.log_likelihood;
    if (!accumulate) continue;
    for (std::size_t e = 0; e < comps.size(); ++e) {
      Stats& t = (*total)[e];
      const Stats& s = r.stats[e];
      t.n += s.n;
      for (int k = 0; k < 4; ++k) t.s1[k] += s.s1[k];
      for (int k = 0; k < 10; ++k) t.s2[k] += s.s2[k];
    }
  }
  return ll;
}

Eigen::Matrix4d from_upper(const double* u) {
  Eigen::Matrix4d m;
  int k = 0;
  for (int r = 0; r < 4; ++r)
    for (int c = r; c < 4; ++c) m(r, c) = m(c, r) = u[k++];
  return m;
}

// The M-step: μ_e ← μ_e + δ, Σ_e ← S_e/N_e + Λ with S_e the scatter about the new
// mean, π_e ← N_e / N. Returns the empty string or why it could not.
std::string m_step(const std::vector<Stats>& stats, const Eigen::Matrix4d& lambda, Gmm4& gmm) {
  double total = 0;
  for (const Stats& s : stats) total += s.n;
  for (std::size_t e = 0; e < stats.size(); ++e) {
    const Stats& s = stats[e];
    if (!(s.n >= kMinSoftCount)) {
      return "Gaussian " + std::to_string(e + 1) + " lost its points (soft count " + std::to_string(s.n) + ")";
    }
    Gaussian4& g = gmm.components[e];
    const Eigen::Vector4d delta = Eigen::Vector4d(s.s1[0], s.s1[1], s.s1[2], s.s1[3]) / s.n;
    g.mean += delta;
    const Eigen::Matrix4d scatter = from_upper(s.s2) - s.n * delta * delta.transpose();
    g.covariance = scatter / s.n + lambda;
    g.prior = s.n / total;
  }
  return {};
}

// Gaussians from a hard assignment of points to E groups.
Gmm4 from_assignment(const Points4& x, const std::vector<int>& group, int e_count,
                     const std::vector<Eigen::Vector4d>& fallback_means, const Eigen::Matrix4d& lambda) {
  std::vector<double> count(static_cast<std::size_t>(e_count), 0.0);
  std::vector<Eigen::Vector4d> sum(static_cast<std::size_t>(e_count), Eigen::Vector4d::Zero());
  for (std::size_t i = 0; i < x.size(); ++i) {
    const auto g = static_cast<std::size_t>(group[i]);
    count[g] += 1;
    sum[g] += x[i];
  }
  Gmm4 gmm;
  gmm.components.resize(static_cast<std::size_t>(e_count));
  std::vector<Eigen::Matrix4d> scatter(static_cast<std::size_t>(e_count), Eigen::Matrix4d::Zero());
  for (std::size_t e = 0; e < gmm.components.size(); ++e) {
    gmm.components[e].mean = count[e] > 0 ? Eigen::Vector4d(sum[e] / count[e]) : fallback_means[e];
  }
  for (std::size_t i = 0; i < x.size(); ++i) {
    const auto g = static_cast<std::size_t>(group[i]);
    const Eigen::Vector4d d = x[i] - gmm.components[g].mean;
    scatter[g] += d * d.transpose();
  }
  double total = 0;
  for (std::size_t e = 0; e < gmm.components.size(); ++e) total += std::max(count[e], 1.0);
  for (std::size_t e = 0; e < gmm.components.size(); ++e) {
    const double n = std::max(count[e], 1.0);  // an empty group starts as one point's worth
    gmm.components[e].covariance = scatter[e] / n + lambda;
    gmm.components[e].prior = n / total;
  }
  return gmm;
}

std::vector<int> phase_slices(const Points4& x, int e_count) {
  std::vector<std::size_t> order(x.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return x[a](0) < x[b](0); });
  std::vector<int> group(x.size());
  const std::size_t n = x.size();
  for (std::size_t k = 0; k < n; ++k) {
    group[order[k]] = static_cast<int>(k * static_cast<std::size_t>(e_count) / n);
  }
  return group;
}

// Every point in a group drawn at random: all Gaussians start near the data's mean and
// covariance, and EM pulls them apart (scikit-learn's init_params='random').
std::vector<int> random_groups(std::size_t n, int e_count, std::uint64_t seed) {
  Rng rng(seed);
  std::vector<int> group(n);
  for (int& g : group) g = static_cast<int>(rng.below(static_cast<std::size_t>(e_count)));
  return group;
}

std::vector<int> kmeans_plus_plus(const Points4& x, int e_count, std::uint64_t seed, int iterations, bool standardise,
                                  std::vector<Eigen::Vector4d>& centres_out) {
  const std::size_t n = x.size();
  const auto k_count = static_cast<std::size_t>(e_count);
  // Standardise so that phase and metres weigh alike.
  Eigen::Vector4d mean = Eigen::Vector4d::Zero(), var = Eigen::Vector4d::Zero();
  for (const auto& p : x) mean += p;
  mean /= static_cast<double>(n);
  for (const auto& p : x) var += (p - mean).cwiseAbs2();
  var /= static_cast<double>(n);
  const Eigen::Vector4d scale = standardise ? Eigen::Vector4d(var.cwiseSqrt().unaryExpr([](double s) { return s > 0 ? 1.0 / s : 1.0; }))
                                            : Eigen::Vector4d::Ones();
  std::vector<Eigen::Vector4d> z(n);
  for (std::size_t i = 0; i < n; ++i) z[i] = (x[i] - mean).cwiseProduct(scale);

  Rng rng(seed);
  std::vector<Eigen::Vector4d> centres;
  centres.push_back(z[rng.below(n)]);
  std::vector<double> d2(n);
  for (std::size_t i = 0; i < n; ++i) d2[i] = (z[i] - centres[0]).squaredNorm();
  // Greedy k-means++ (as scikit-learn's KMeans): each new centre is the best, by the
  // potential Σ min d², of 2 + ⌊ln k⌋ candidates drawn in proportion to d².
  const int trials = 2 + static_cast<int>(std::log(static_cast<double>(k_count)));
  std::vector<double> candidate_d2(n), best_d2(n);
  while (centres.size() < k_count) {
    double total = 0;
    for (const double v : d2) total += v;
    double best_potential = std::numeric_limits<double>::infinity();
    std::size_t best_pick = n - 1;
    for (int t = 0; t < trials; ++t) {
      std::size_t pick = n - 1;
      if (total > 0) {
        const double u = rng.uniform() * total;
        double acc = 0;
        for (std::size_t i = 0; i < n; ++i) {
          acc += d2[i];
          if (acc > u) {
            pick = i;
            break;
          }
        }
      } else {
        pick = rng.below(n);
      }
      double potential = 0;
      for (std::size_t i = 0; i < n; ++i) {
        candidate_d2[i] = std::min(d2[i], (z[i] - z[pick]).squaredNorm());
        potential += candidate_d2[i];
      }
      if (potential < best_potential) {
        best_potential = potential;
        best_pick = pick;
        best_d2.swap(candidate_d2);
      }
    }
    centres.push_back(z[best_pick]);
    d2.swap(best_d2);
  }

  std::vector<int> group(n, -1);
  for (int it = 0; it <= iterations; ++it) {
    bool changed = false;
    for (std::size_t i = 0; i < n; ++i) {
      int best = 0;
      double best_d = (z[i] - centres[0]).squaredNorm();
      for (std::size_t k = 1; k < k_count; ++k) {
        const double d = (z[i] - centres[k]).squaredNorm();
        if (d < best_d) {
          best_d = d;
          best = static_cast<int>(k);
        }
      }
      if (group[i] != best) {
        group[i] = best;
        changed = true;
      }
    }
    if (!changed || it == iterations) break;
    std::vector<Eigen::Vector4d> sum(k_count, Eigen::Vector4d::Zero());
    std::vector<double> count(k_count, 0.0);
    for (std::size_t i = 0; i < n; ++i) {
      sum[static_cast<std::size_t>(group[i])] += z[i];
      count[static_cast<std::size_t>(group[i])] += 1;
    }
    for (std::size_t k = 0; k < k_count; ++k)
      if (count[k] > 0) centres[k] = sum[k] / count[k];  // an empty group keeps its centre
  }
  centres_out.resize(k_count);
  for (std::size_t k = 0; k < k_count; ++k) centres_out[k] = centres[k].cwiseQuotient(scale) + mean;
  return group;
}

}  // namespace

int gmm_parameter_count(int gaussians) { return gaussians * (1 + 4 + 10) - 1; }

Eigen::Vector4d regularisation_of(const Points4& points, const EmOptions& options) {
  if (points.empty() || options.relative_regularisation == 0) return options.regularisation;
  Eigen::Vector4d mean = Eigen::Vector4d::Zero(), var = Eigen::Vector4d::Zero();
  for (const auto& p : points) mean += p;
  mean /= static_cast<double>(points.size());
  for (const auto& p : points) var += (p - mean).cwiseAbs2();
  var /= static_cast<double>(points.size());
  // Positions share one floor (the mean of their variances), so a guide's width does not
  // depend on how its task happens to be turned in the base frame; the phase has its own.
  const double position = (var(1) + var(2) + var(3)) / 3;
  return options.regularisation + options.relative_regularisation * Eigen::Vector4d(var(0), position, position, position);
}

EmInit restart_init(int restart) {
  constexpr EmInit kCycle[4] = {EmInit::kmeans_raw, EmInit::seeding_raw, EmInit::random_groups,
                                EmInit::kmeans_plus_plus};
  return restart == 0 ? EmInit::phase_slices : kCycle[(restart - 1) % 4];
}

std::uint64_t restart_seed(std::uint64_t seed, int gaussians, int restart) {
  return derive_seed(seed, static_cast<std::uint64_t>(gaussians), static_cast<std::uint64_t>(restart));
}

EmFit fit_gmm(const Points4& points, int gaussians, EmInit init, std::uint64_t seed, const EmOptions& options) {
  if (gaussians < 1 || gaussians > kMaxGaussiansEm) throw std::invalid_argument("fit_gmm: 1..64 Gaussians");
  if (points.size() < static_cast<std::size_t>(gaussians)) {
    EmFit f;
    f.failure = "fewer points (" + std::to_string(points.size()) + ") than Gaussians";
    return f;
  }
  // Work about the data mean: better conditioned sums, same likelihood.
  Eigen::Vector4d centre = Eigen::Vector4d::Zero();
  for (const auto& p : points) centre += p;
  centre /= static_cast<double>(points.size());
  Points4 x(points.size());
  for (std::size_t i = 0; i < x.size(); ++i) x[i] = points[i] - centre;

  const Eigen::Vector4d lambda = regularisation_of(x, options);
  const Eigen::Matrix4d lambda_matrix = lambda.asDiagonal();
  std::vector<Eigen::Vector4d> fallback(static_cast<std::size_t>(gaussians), Eigen::Vector4d::Zero());
  std::vector<int> group = init == EmInit::phase_slices   ? phase_slices(x, gaussians)
                           : init == EmInit::random_groups ? random_groups(x.size(), gaussians, seed)
                               : kmeans_plus_plus(x, gaussians, seed,
                                                  init == EmInit::seeding_raw ? 0 : options.kmeans_iterations,
                                                  init == EmInit::kmeans_plus_plus, fallback);
  Gmm4 gmm = from_assignment(x, group, gaussians, fallback, lambda_matrix);

  EmFit fit;
  std::vector<Prepared> comps(static_cast<std::size_t>(gaussians));
  std::vector<Stats> stats;
  double previous = 0;
  for (int t = 0; t < options.max_iterations; ++t) {
    for (std::size_t e = 0; e < comps.size(); ++e) {
      if (!prepare(gmm.components[e], lambda, comps[e])) {
        fit.failure = "Gaussian " + std::to_string(e + 1) + ": covariance is not positive definite";
        break;
      }
    }
    if (!fit.failure.empty()) break;
    // With the penalty in each Gaussian's weight, the E-step's sum is J itself.
    const double objective = e_step(x, comps, true, options.threads, &stats);
    if (!std::isfinite(objective)) {
      fit.failure = "the log-likelihood is not finite";
      break;
    }
    fit.objective_trace.push_back(objective);
    fit.iterations = t + 1;
    fit.gmm = gmm;
    fit.objective = objective;
    if (t > 0 && std::fabs(objective - previous) <= options.tolerance * std::fabs(objective)) {
      fit.converged = true;
      break;
    }
    previous = objective;
    if (t + 1 == options.max_iterations) break;
    if (std::string why = m_step(stats, lambda_matrix, gmm); !why.empty()) {
      fit.failure = why;
      break;
    }
  }
  if (fit.failure.empty()) {
    // log L at the fit: one more pass, without the penalty (the same pass when λ = 0).
    if (lambda.isZero()) {
      fit.log_likelihood = fit.objective;
    } else {
      for (std::size_t e = 0; e < comps.size(); ++e) prepare(fit.gmm.components[e], Eigen::Vector4d::Zero(), comps[e]);
      fit.log_likelihood = e_step(x, comps, false, options.threads, nullptr);
    }
  }
  for (auto& g : fit.gmm.components) g.mean += centre;
  return fit;
}

EmFit fit_gmm_restarts(const Points4& points, int gaussians, int restarts, std::uint64_t seed,
                       const EmOptions& options, std::vector<double>* restart_objectives) {
  if (restarts < 1) throw std::invalid_argument("fit_gmm_restarts: at least one run");
  EmFit best;
  bool have = false;
  if (restart_objectives != nullptr) restart_objectives->clear();
  for (int r = 0; r < restarts; ++r) {
    EmFit f = fit_gmm(points, gaussians, restart_init(r), restart_seed(seed, gaussians, r), options);
    const bool ok = f.failure.empty();
    if (restart_objectives != nullptr) {
      restart_objectives->push_back(ok ? f.objective : -std::numeric_limits<double>::infinity());
    }
    if (!have || (ok && (!best.failure.empty() || f.objective > best.objective))) {
      best = std::move(f);
      have = true;
    }
  }
  return best;
}

double gmm_log_likelihood(const Gmm4& gmm, const Points4& points) {
  std::vector<Prepared> comps(gmm.components.size());
  for (std::size_t e = 0; e < comps.size(); ++e) {
    if (!prepare(gmm.components[e], Eigen::Vector4d::Zero(), comps[e])) {
      throw std::invalid_argument("gmm_log_likelihood: Gaussian " + std::to_string(e + 1) +
                                  " is not positive definite");
    }
  }
  return e_step(points, comps, false, 1, nullptr);
}

}  // namespace pvg::host::train
