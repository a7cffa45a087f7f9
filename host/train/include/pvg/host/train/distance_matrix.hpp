// DTW distances between all demonstrations, spread over every core.
//
// Distances are normalised to metres: d(a, b) = sqrt(dtw_cost(a, b) / max(|a|, |b|)),
// an RMS distance between matched samples, so a cut height or a cap reads in metres.
// A finite cap says "pairs farther apart than this need not be known exactly": such a
// pair is stored as the cap itself, and LB_Keogh skips pairs whose bound is above the
// cap while early abandoning stops those proven above it. The result with pruning is
// identical to computing every pair in full and applying the cap.
#pragma once

#include <cstddef>
#include <vector>

#include "pvg/host/train/dtw.hpp"
#include "pvg/host/train/progress.hpp"

namespace pvg::host::train {

struct DistanceMatrix {
  std::size_t size = 0;
  std::vector<double> distance_m;  // size × size, row-major, symmetric, zero diagonal
  double cap_m = kInfinity;        // stored value of every pair at or beyond the cap
  std::size_t pairs = 0;             // size·(size − 1)/2
  std::size_t skipped_by_bound = 0;  // pairs LB_Keogh proved beyond the cap
  std::size_t abandoned = 0;         // pairs early abandoning proved beyond the cap

  double at(std::size_t i, std::size_t j) const { return distance_m[i * size + j]; }
};

struct NearestNeighbours {
  std::vector<double> distance_m;  // to each series' nearest other series (exact)
  std::vector<std::size_t> index;  // which one (lowest index on ties)
  std::size_t dtw_computed = 0;    // DTW runs needed (the rest were pruned by the bound)
};

double normalised_distance(double cost, std::size_t n, std::size_t m);

class DtwIndex {
 public:
  // band_fraction: the Sakoe–Chiba window as a fraction of the longer series' length.
  // threads: 0 for every core. The lower bounds need equal lengths; for series of mixed
  // lengths nothing is pruned (results stay exact).
  DtwIndex(std::vector<Series> series, double band_fraction, int threads);

  std::size_t size() const { return series_.size(); }
  std::size_t window_for(std::size_t i, std::size_t j) const;

  // Exact nearest neighbour of each series (needs ≥ 2 series), with pruning by the bound
  // and early abandoning at the best distance found so far.
  NearestNeighbours nearest_neighbours(Progress* progress = nullptr) const;

  // All pairs; `prune` = false computes every pair in full (same result, for checking).
  DistanceMatrix matrix(double cap_m = kInfinity, bool prune = true, Progress* progress = nullptr) const;

 private:
  bool bounds_usable() const { return equal_lengths_; }
  void ensure_bounds() const;
  double bound(std::size_t i, std::size_t j) const { return bounds_[i * series_.size() + j]; }

  std::vector<Series> series_;
  double band_fraction_;
  int threads_;
  bool equal_lengths_ = true;
  std::size_t window_ = 0;                 // for equal lengths
  mutable std::vector<Envelope> envelopes_;
  mutable std::vector<double> bounds_;     // symmetric max(LB(i→j), LB(j→i)) as a cost [m²]
};

}  // namespace pvg::host::train
