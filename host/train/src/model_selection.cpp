#include "pvg/host/train/model_selection.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

#include "pvg/host/train/parallel.hpp"

namespace pvg::host::train {

double bic_score(double log_likelihood, int gaussians, std::size_t points) {
  return -2.0 * log_likelihood + gmm_parameter_count(gaussians) * std::log(static_cast<double>(points));
}

Selection select_gaussians(const Points4& points, const SelectionOptions& o) {
  const int lo = o.fixed_gaussians > 0 ? o.fixed_gaussians : o.min_gaussians;
  const int hi = o.fixed_gaussians > 0 ? o.fixed_gaussians : o.max_gaussians;
  if (lo < 1 || hi < lo || o.restarts < 1) throw std::invalid_argument("select_gaussians: bad range");
  const auto counts = static_cast<std::size_t>(hi - lo + 1);
  const auto restarts = static_cast<std::size_t>(o.restarts);

  // Every (count, restart) fit is independent; the largest counts go first so the
  // slowest fits do not end up last on one core.
  std::vector<EmFit> fits(counts * restarts);
  EmOptions em = o.em;
  em.threads = 1;
  if (o.progress != nullptr) o.progress->start("EM fits", fits.size());
  parallel_for(fits.size(), o.threads, [&](std::size_t item) {
    const std::size_t c = counts - 1 - item / restarts;
    const int r = static_cast<int>(item % restarts);
    const int e = lo + static_cast<int>(c);
    const EmInit init = o.phase_slices_first ? restart_init(r) : EmInit::kmeans_plus_plus;
    fits[c * restarts + static_cast<std::size_t>(r)] = fit_gmm(points, e, init, restart_seed(o.seed, e, r), em);
    if (o.progress != nullptr) o.progress->advance();
  });
  if (o.progress != nullptr) o.progress->finish();

  Selection sel;
  std::vector<std::size_t> best_of(counts);
  std::vector<CoreGmr> gmrs(counts);
  double best_bic = std::numeric_limits<double>::infinity();
  for (std::size_t c = 0; c < counts; ++c) {
    BicEntry entry;
    entry.gaussians = lo + static_cast<int>(c);
    std::size_t best = c * restarts;
    for (std::size_t r = 0; r < restarts; ++r) {
      const EmFit& f = fits[c * restarts + r];
      entry.restart_objectives.push_back(f.failure.empty() ? f.objective : -std::numeric_limits<double>::infinity());
      const EmFit& b = fits[best];
      if (f.failure.empty() && (!b.failure.empty() || f.objective > b.objective)) best = c * restarts + r;
    }
    best_of[c] = best;
    const EmFit& f = fits[best];
    entry.log_likelihood = f.log_likelihood;
    entry.objective = f.objective;
    entry.iterations = f.iterations;
    entry.converged = f.converged;
    entry.bic = std::numeric_limits<double>::infinity();
    if (!f.failure.empty()) {
      entry.problem = "EM failed in every restart: " + f.failure;
    } else if (o.check_gmr) {
      entry.problem = precompute_gmr(f.gmm, gmrs[c]);
    }
    if (entry.problem.empty()) {
      entry.bic = bic_score(f.log_likelihood, entry.gaussians, points.size());
      if (entry.bic < best_bic) {
        best_bic = entry.bic;
        sel.chosen = entry.gaussians;
      }
    }
    sel.curve.push_back(std::move(entry));
  }
  if (sel.chosen > 0) {
    const auto c = static_cast<std::size_t>(sel.chosen - lo);
    sel.fit = std::move(fits[best_of[c]]);
    sel.gmr = gmrs[c];
  }
  return sel;
}

}  // namespace pvg::host::train
