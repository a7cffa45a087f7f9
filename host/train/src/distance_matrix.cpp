#include "pvg/host/train/distance_matrix.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <numeric>
#include <stdexcept>

#include "pvg/host/train/parallel.hpp"

namespace pvg::host::train {

double normalised_distance(double cost, std::size_t n, std::size_t m) {
  return std::sqrt(cost / static_cast<double>(std::max(n, m)));
}

DtwIndex::DtwIndex(std::vector<Series> series, double band_fraction, int threads)
    : series_(std::move(series)), band_fraction_(band_fraction), threads_(threads) {
  for (const Series& s : series_) {
    if (s.empty()) throw std::invalid_argument("DtwIndex: empty series");
    if (s.size() != series_.front().size()) equal_lengths_ = false;
  }
  if (!series_.empty()) window_ = window_for_fraction(series_.front().size(), band_fraction_);
}

std::size_t DtwIndex::window_for(std::size_t i, std::size_t j) const {
  const std::size_t n = series_[i].size(), m = series_[j].size();
  return window_for_fraction(std::max(n, m), band_fraction_);
}

void DtwIndex::ensure_bounds() const {
  if (!bounds_.empty() || !bounds_usable()) return;
  const std::size_t n = series_.size();
  envelopes_.resize(n);
  parallel_for(n, threads_, [&](std::size_t i) { envelopes_[i] = make_envelope(series_[i], window_); });
  std::vector<double> directed(n * n, 0.0);
  parallel_for(n, threads_, [&](std::size_t i) {
    for (std::size_t j = 0; j < n; ++j) {
      if (j != i) directed[i * n + j] = lb_keogh(series_[i], envelopes_[j]);
    }
  });
  bounds_.assign(n * n, 0.0);
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = 0; j < n; ++j) bounds_[i * n + j] = std::max(directed[i * n + j], directed[j * n + i]);
}

NearestNeighbours DtwIndex::nearest_neighbours(Progress* progress) const {
  const std::size_t n = series_.size();
  if (n < 2) throw std::invalid_argument("nearest_neighbours: need at least 2 series");
  ensure_bounds();
  NearestNeighbours out;
  out.distance_m.assign(n, kInfinity);
  out.index.assign(n, 0);
  std::vector<std::size_t> computed(n, 0);
  if (progress != nullptr) progress->start("nearest neighbours", n);
  parallel_for(n, threads_, [&](std::size_t i) {
    std::vector<std::size_t> order;
    for (std::size_t j = 0; j < n; ++j)
      if (j != i) order.push_back(j);
    const bool pruning = bounds_usable();
    if (pruning) {
      std::stable_sort(order.begin(), order.end(),
                       [&](std::size_t a, std::size_t b) { return bound(i, a) < bound(i, b); });
    }
    std::vector<double> rows(series_[i].size() + 1, 0.0);
    double best = kInfinity;
    std::size_t best_j = order.front();
    for (const std::size_t j : order) {
      if (pruning && bound(i, j) > best) break;  // sorted: no later j can beat best
      const double* rest = nullptr;
      if (pruning) {
        lb_keogh(series_[i], envelopes_[j], rows.data());
        rows.back() = 0;
        for (std::size_t r = rows.size() - 1; r-- > 0;) rows[r] += rows[r + 1];
        rest = rows.data();
      }
      const double cost = dtw_cost(series_[i], series_[j], window_for(i, j), best, rest);
      ++computed[i];
      if (cost < best || (cost == best && j < best_j)) {
        best = cost;
        best_j = j;
      }
    }
    out.distance_m[i] = normalised_distance(best, series_[i].size(), series_[best_j].size());
    out.index[i] = best_j;
    if (progress != nullptr) progress->advance();
  });
  if (progress != nullptr) progress->finish();
  out.dtw_computed = std::accumulate(computed.begin(), computed.end(), std::size_t{0});
  return out;
}

DistanceMatrix DtwIndex::matrix(double cap_m, bool prune, Progress* progress) const {
  const std::size_t n = series_.size();
  DistanceMatrix out;
  out.size = n;
  out.cap_m = cap_m;
  out.distance_m.assign(n * n, 0.0);
  out.pairs = n < 2 ? 0 : n * (n - 1) / 2;
  const bool pruning = prune && cap_m < kInfinity && bounds_usable();
  if (pruning) ensure_bounds();

  // The cap as a cost for a pair of lengths (n_i, n_j); a pair whose cost exceeds it
  // is stored as the cap, whichever way that is found out.
  const auto cap_cost = [&](std::size_t i, std::size_t j) {
    return cap_m < kInfinity ? cap_m * cap_m * static_cast<double>(std::max(series_[i].size(), series_[j].size()))
                             : kInfinity;
  };

  // Batches: one query row, up to kDtwLanes targets of one length each.
  struct Batch {
    std::size_t query;
    std::vector<std::size_t> targets;
  };
  std::vector<Batch> batches;
  std::size_t skipped = 0;
  for (std::size_t i = 0; i + 1 < n; ++i) {
    Batch b{i, {}};
    for (std::size_t j = i + 1; j < n; ++j) {
      if (pruning && bound(i, j) > cap_cost(i, j)) {
        out.distance_m[i * n + j] = out.distance_m[j * n + i] = cap_m;
        ++skipped;
        continue;
      }
      const bool fits = b.targets.empty() || (b.targets.size() < static_cast<std::size_t>(kDtwLanes) &&
                                              series_[b.targets.front()].size() == series_[j].size());
      if (!fits) {
        batches.push_back(std::move(b));
        b = Batch{i, {}};
      }
      b.targets.push_back(j);
    }
    if (!b.targets.empty()) batches.push_back(std::move(b));
  }
  out.skipped_by_bound = skipped;

  std::vector<std::size_t> abandoned(batches.size(), 0);
  if (progress != nullptr) progress->start("DTW distance matrix", out.pairs);
  if (progress != nullptr && skipped > 0) progress->advance(skipped);
  parallel_for(batches.size(), threads_, [&](std::size_t bi) {
    const Batch& b = batches[bi];
    const std::size_t i = b.query;
    const int count = static_cast<int>(b.targets.size());
    const Series* targets[kDtwLanes];
    double thresholds[kDtwLanes];
    const double* rests[kDtwLanes] = {nullptr, nullptr, nullptr, nullptr};
    std::vector<double> rows;
    if (pruning) rows.assign(static_cast<std::size_t>(count) * (series_[i].size() + 1), 0.0);
    for (int l = 0; l < count; ++l) {
      const std::size_t j = b.targets[static_cast<std::size_t>(l)];
      targets[l] = &series_[j];
      thresholds[l] = pruning ? cap_cost(i, j) : kInfinity;
      if (pruning) {
        double* r = rows.data() + static_cast<std::size_t>(l) * (series_[i].size() + 1);
        lb_keogh(series_[i], envelopes_[j], r);
        r[series_[i].size()] = 0;
        for (std::size_t k = series_[i].size(); k-- > 0;) r[k] += r[k + 1];
        rests[l] = r;
      }
    }
    double cost[kDtwLanes];
    dtw_cost_lanes(series_[i], targets, count, window_for(i, b.targets.front()), thresholds, rests, cost);
    for (int l = 0; l < count; ++l) {
      const std::size_t j = b.targets[static_cast<std::size_t>(l)];
      double d;
      if (cost[l] == kInfinity) {
        d = cap_m;
        ++abandoned[bi];
      } else if (cost[l] > cap_cost(i, j)) {
        d = cap_m;
      } else {
        d = normalised_distance(cost[l], series_[i].size(), series_[j].size());
      }
      out.distance_m[i * n + j] = out.distance_m[j * n + i] = d;
    }
    if (progress != nullptr) progress->advance(b.targets.size());
  });
  if (progress != nullptr) progress->finish();
  out.abandoned = std::accumulate(abandoned.begin(), abandoned.end(), std::size_t{0});
  return out;
}

}  // namespace pvg::host::train
