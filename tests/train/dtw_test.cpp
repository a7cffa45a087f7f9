// DTW against a brute-force reference, the lower bound and early abandoning against the
// full computation, and the pruned distance matrix against the unpruned one.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "pvg/host/train/distance_matrix.hpp"
#include "pvg/host/train/dtw.hpp"
#include "support.hpp"

namespace pvg::host::train {
namespace {

// The textbook O(n·m) recurrence over the whole matrix; cells outside |i − j| ≤ w are
// unreachable.
double reference_dtw(const Series& a, const Series& b, std::size_t w) {
  const std::size_t n = a.size(), m = b.size();
  std::vector<double> d((n + 1) * (m + 1), kInfinity);
  const auto at = [&](std::size_t i, std::size_t j) -> double& { return d.at(i * (m + 1) + j); };
  d.at(0) = 0;
  for (std::size_t i = 1; i <= n; ++i) {
    for (std::size_t j = 1; j <= m; ++j) {
      const std::size_t gap = i > j ? i - j : j - i;
      if (gap > w) continue;
      const double cost = (a[i - 1] - b[j - 1]).squaredNorm();
      at(i, j) = cost + std::min({at(i - 1, j), at(i, j - 1), at(i - 1, j - 1)});
    }
  }
  return at(n, m);
}

Series random_series(std::size_t n, test::Rng& rng) {
  Series s(n);
  for (auto& p : s) p = Eigen::Vector3d(rng.normal(), rng.normal(), rng.normal());
  return s;
}

TEST(Dtw, FullBandEqualsBruteForceOnRandomSeries) {
  test::Rng rng(11);
  for (int trial = 0; trial < 200; ++trial) {
    const std::size_t n = 1 + rng.below(40), m = 1 + rng.below(40);
    const Series a = random_series(n, rng), b = random_series(m, rng);
    const double ref = reference_dtw(a, b, std::max(n, m));
    const double got = dtw_cost(a, b, std::max(n, m));
    ASSERT_NEAR(got, ref, 1e-12 * ref) << "n=" << n << " m=" << m;
  }
}

TEST(Dtw, BandEqualsBruteForceRestrictedToTheBand) {
  test::Rng rng(12);
  for (int trial = 0; trial < 200; ++trial) {
    const std::size_t n = 2 + rng.below(40), m = 2 + rng.below(40);
    const std::size_t w = rng.below(10);
    const Series a = random_series(n, rng), b = random_series(m, rng);
    const double ref = reference_dtw(a, b, effective_window(n, m, w));
    ASSERT_NEAR(dtw_cost(a, b, w), ref, 1e-12 * ref) << "n=" << n << " m=" << m << " w=" << w;
  }
}

TEST(Dtw, IdenticalSeriesCostNothingAndCostIsSymmetric) {
  test::Rng rng(13);
  const Series a = random_series(30, rng), b = random_series(25, rng);
  EXPECT_EQ(dtw_cost(a, a, 3), 0.0);
  EXPECT_DOUBLE_EQ(dtw_cost(a, b, 30), dtw_cost(b, a, 30));
}

TEST(Dtw, LanesAreBitIdenticalToSinglePairs) {
  test::Rng rng(14);
  const Series q = test::random_walk(60, rng);
  std::vector<Series> t;
  for (int i = 0; i < 4; ++i) t.push_back(test::random_walk(60, rng));
  for (int count = 1; count <= kDtwLanes; ++count) {
    const Series* ptr[kDtwLanes] = {&t[0], &t[1], &t[2], &t[3]};
    const double thr[kDtwLanes] = {kInfinity, kInfinity, kInfinity, kInfinity};
    double out[kDtwLanes];
    dtw_cost_lanes(q, ptr, count, 6, thr, nullptr, out);
    for (int l = 0; l < count; ++l) EXPECT_EQ(out[l], dtw_cost(q, t[static_cast<std::size_t>(l)], 6)) << count;
  }
}

TEST(Dtw, LbKeoghNeverExceedsTheCost) {
  test::Rng rng(15);
  for (int trial = 0; trial < 300; ++trial) {
    const std::size_t n = 5 + rng.below(60);
    const std::size_t w = rng.below(n);
    const Series a = test::random_walk(n, rng), b = test::random_walk(n, rng);
    std::vector<double> rows(n);
    const double lb = lb_keogh(a, make_envelope(b, w), rows.data());
    const double cost = dtw_cost(a, b, w);
    ASSERT_LE(lb, cost * (1 + 1e-12)) << "n=" << n << " w=" << w;
    double sum = 0;
    for (const double r : rows) sum += r;
    ASSERT_NEAR(sum, lb, 1e-12 * (1 + lb));
  }
}

TEST(Dtw, EnvelopeIsTheRunningMinimumAndMaximum) {
  test::Rng rng(16);
  const Series s = test::random_walk(50, rng);
  const std::size_t w = 4;
  const Envelope env = make_envelope(s, w);
  for (std::size_t i = 0; i < s.size(); ++i) {
    for (int d = 0; d < 3; ++d) {
      double lo = kInfinity, hi = -kInfinity;
      for (std::size_t j = i > w ? i - w : 0; j <= std::min(s.size() - 1, i + w); ++j) {
        lo = std::min(lo, s[j](d));
        hi = std::max(hi, s[j](d));
      }
      ASSERT_EQ(env.lower[i](d), lo);
      ASSERT_EQ(env.upper[i](d), hi);
    }
  }
}

TEST(Dtw, EarlyAbandoningReturnsInfinityExactlyWhenTheCostIsAboveTheThreshold) {
  test::Rng rng(17);
  int abandoned = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const std::size_t n = 20 + rng.below(30);
    const std::size_t w = 1 + rng.below(8);
    const Series a = test::random_walk(n, rng), b = test::random_walk(n, rng);
    const double cost = dtw_cost(a, b, w);
    std::vector<double> rest(n + 1, 0.0);
    lb_keogh(a, make_envelope(b, w), rest.data());
    rest[n] = 0;
    for (std::size_t r = n; r-- > 0;) rest[r] += rest[r + 1];
    for (const double scale : {0.3, 0.9, 0.999, 1.001, 2.0}) {
      const double thr = cost * scale;
      for (const double* bound : {static_cast<const double*>(nullptr), static_cast<const double*>(rest.data())}) {
        const double got = dtw_cost(a, b, w, thr, bound);
        if (cost > thr) {
          // Abandoned, or completed (the proof may only come at the last row) with the
          // same cost: either way never a value below the threshold.
          ASSERT_TRUE(got == kInfinity || got == cost);
          abandoned += got == kInfinity;
        } else {
          ASSERT_EQ(got, cost);
        }
      }
    }
  }
  EXPECT_GT(abandoned, 100);  // the test exercises abandoning, not just full runs
}

// Three groups of noisy copies of three random walks: near pairs and far pairs.
std::vector<Series> grouped_walks(std::size_t per_group, std::size_t length, std::uint64_t seed) {
  test::Rng rng(seed);
  std::vector<Series> out;
  for (int g = 0; g < 3; ++g) {
    const Series base = test::random_walk(length, rng);
    for (std::size_t k = 0; k < per_group; ++k) {
      Series s = base;
      for (auto& p : s) p += 0.5 * Eigen::Vector3d(rng.normal(), rng.normal(), rng.normal());
      out.push_back(s);
    }
  }
  return out;
}

TEST(DistanceMatrix, PrunedEqualsUnprunedForEveryCap) {
  const std::vector<Series> s = grouped_walks(6, 80, 18);
  const DtwIndex index(s, 0.1, 2);
  const DistanceMatrix full = index.matrix();
  std::vector<double> off;
  for (std::size_t i = 0; i < s.size(); ++i)
    for (std::size_t j = i + 1; j < s.size(); ++j) off.push_back(full.at(i, j));
  std::sort(off.begin(), off.end());
  std::size_t skipped = 0, abandoned = 0;
  for (const double q : {0.1, 0.3, 0.5, 0.8}) {
    const double cap = off[static_cast<std::size_t>(q * static_cast<double>(off.size()))];
    const DistanceMatrix pruned = index.matrix(cap, true);
    const DistanceMatrix unpruned = index.matrix(cap, false);
    EXPECT_EQ(unpruned.skipped_by_bound + unpruned.abandoned, 0u);
    ASSERT_EQ(pruned.distance_m, unpruned.distance_m) << "cap " << cap;
    for (std::size_t k = 0; k < full.distance_m.size(); ++k) {
      ASSERT_EQ(pruned.distance_m[k], std::min(full.distance_m[k], cap));
    }
    skipped += pruned.skipped_by_bound;
    abandoned += pruned.abandoned;
  }
  EXPECT_GT(skipped, 0u);   // the lower bound did skip pairs
  EXPECT_GT(abandoned, 0u); // and early abandoning did stop some
}

TEST(DistanceMatrix, MatchesPairwiseDtwAndIsSymmetric) {
  const std::vector<Series> s = grouped_walks(3, 40, 19);
  const DtwIndex index(s, 0.2, 1);
  const DistanceMatrix m = index.matrix();
  for (std::size_t i = 0; i < s.size(); ++i) {
    EXPECT_EQ(m.at(i, i), 0.0);
    for (std::size_t j = 0; j < s.size(); ++j) {
      if (i == j) continue;
      EXPECT_EQ(m.at(i, j), m.at(j, i));
      const double ref = std::sqrt(reference_dtw(s[std::min(i, j)], s[std::max(i, j)], 8) / 40.0);
      EXPECT_NEAR(m.at(i, j), ref, 1e-12 * ref);
    }
  }
}

TEST(DistanceMatrix, DoesNotDependOnTheThreadCount) {
  const std::vector<Series> s = grouped_walks(5, 60, 20);
  const DistanceMatrix one = DtwIndex(s, 0.1, 1).matrix(2.0, true);
  const DistanceMatrix three = DtwIndex(s, 0.1, 3).matrix(2.0, true);
  EXPECT_EQ(one.distance_m, three.distance_m);
  EXPECT_EQ(one.abandoned, three.abandoned);
}

TEST(DistanceMatrix, MixedLengthsAreExactWithoutPruning) {
  test::Rng rng(21);
  std::vector<Series> s;
  for (std::size_t k = 0; k < 7; ++k) s.push_back(test::random_walk(30 + 3 * k, rng));
  const DtwIndex index(s, 0.1, 2);
  const DistanceMatrix m = index.matrix(5.0, true);
  EXPECT_EQ(m.skipped_by_bound, 0u);
  for (std::size_t i = 0; i < s.size(); ++i) {
    for (std::size_t j = i + 1; j < s.size(); ++j) {
      const std::size_t len = std::max(s[i].size(), s[j].size());
      const double d = std::sqrt(reference_dtw(s[i], s[j], effective_window(s[i].size(), s[j].size(), index.window_for(i, j))) /
                                 static_cast<double>(len));
      EXPECT_NEAR(m.at(i, j), std::min(d, 5.0), 1e-12 * d);
    }
  }
}

TEST(NearestNeighbours, ExactDespitePruning) {
  const std::vector<Series> s = grouped_walks(5, 70, 22);
  const DtwIndex index(s, 0.1, 2);
  const DistanceMatrix full = index.matrix();
  const NearestNeighbours nn = index.nearest_neighbours();
  for (std::size_t i = 0; i < s.size(); ++i) {
    double best = kInfinity;
    std::size_t best_j = 0;
    for (std::size_t j = 0; j < s.size(); ++j) {
      if (j != i && full.at(i, j) < best) {
        best = full.at(i, j);
        best_j = j;
      }
    }
    EXPECT_EQ(nn.distance_m[i], best) << i;
    EXPECT_EQ(nn.index[i], best_j) << i;
  }
  EXPECT_LT(nn.dtw_computed, s.size() * (s.size() - 1));  // the bound saved work
}

}  // namespace
}  // namespace pvg::host::train
