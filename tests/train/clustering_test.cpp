// Hierarchical clustering: the linkage arithmetic, the cuts, and recovery of tasks from
// synthetic demonstrations with the automatic cut.
#include <gtest/gtest.h>

#include <map>
#include <set>

#include "pvg/host/train/clustering.hpp"
#include "pvg/host/train/cupboard_synth.hpp"
#include "pvg/host/train/resample.hpp"
#include "pvg/host/train/trainer.hpp"

namespace pvg::host::train {
namespace {

DistanceMatrix matrix_of(const std::vector<std::vector<double>>& rows) {
  DistanceMatrix m;
  m.size = rows.size();
  for (const auto& r : rows) m.distance_m.insert(m.distance_m.end(), r.begin(), r.end());
  return m;
}

TEST(Clustering, AverageLinkageHeightsAreMeanPairDistances) {
  // Points on a line at 0, 1, 3, 7.
  const double p[] = {0, 1, 3, 7};
  std::vector<std::vector<double>> rows(4, std::vector<double>(4));
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) rows[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)] = std::abs(p[i] - p[j]);
  const Dendrogram avg = agglomerate(matrix_of(rows), Linkage::average);
  ASSERT_EQ(avg.merges.size(), 3u);
  EXPECT_EQ(avg.merges[0].a, 0u);
  EXPECT_EQ(avg.merges[0].b, 1u);
  EXPECT_DOUBLE_EQ(avg.merges[0].height_m, 1.0);
  EXPECT_DOUBLE_EQ(avg.merges[1].height_m, (3.0 + 2.0) / 2);       // {0,1} with 3
  EXPECT_EQ(avg.merges[1].b, 4u);                                  // merge 0's cluster
  EXPECT_DOUBLE_EQ(avg.merges[2].height_m, (7.0 + 6.0 + 4.0) / 3);  // {0,1,3} with 7
  EXPECT_EQ(avg.merges[2].size, 4u);

  const Dendrogram single = agglomerate(matrix_of(rows), Linkage::single);
  EXPECT_DOUBLE_EQ(single.merges[1].height_m, 2.0);
  EXPECT_DOUBLE_EQ(single.merges[2].height_m, 4.0);
  const Dendrogram complete = agglomerate(matrix_of(rows), Linkage::complete);
  EXPECT_DOUBLE_EQ(complete.merges[1].height_m, 3.0);
  EXPECT_DOUBLE_EQ(complete.merges[2].height_m, 7.0);
}

TEST(Clustering, CutsGiveLabelsInOrderOfFirstMember) {
  const double p[] = {10, 0, 10.5, 0.5, 30};
  std::vector<std::vector<double>> rows(5, std::vector<double>(5));
  for (int i = 0; i < 5; ++i)
    for (int j = 0; j < 5; ++j) rows[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)] = std::abs(p[i] - p[j]);
  const Dendrogram t = agglomerate(matrix_of(rows), Linkage::average);
  EXPECT_EQ(cut_at_height(t, 1.0), (std::vector<int>{0, 1, 0, 1, 2}));
  EXPECT_EQ(cut_at_height(t, 0.1), (std::vector<int>{0, 1, 2, 3, 4}));
  EXPECT_EQ(cut_into_clusters(t, 3), (std::vector<int>{0, 1, 0, 1, 2}));
  EXPECT_EQ(cut_into_clusters(t, 2), (std::vector<int>{0, 0, 0, 0, 1}));
  EXPECT_EQ(cut_into_clusters(t, 1), (std::vector<int>{0, 0, 0, 0, 0}));
  EXPECT_THROW(cut_into_clusters(t, 6), std::invalid_argument);
}

TEST(Clustering, AutomaticCutIsFactorTimesMedianNearestNeighbour) {
  AutoCut rule;
  EXPECT_DOUBLE_EQ(automatic_cut_height({0.01, 0.03, 0.02}, rule), 4.0 * 0.02);
  EXPECT_DOUBLE_EQ(automatic_cut_height({0.01, 0.03, 0.02, 0.04}, rule), 4.0 * 0.025);
  EXPECT_DOUBLE_EQ(automatic_cut_height({0.0001, 0.0001}, rule), 4.0 * AutoCut::kSpreadFloorM);
}

// Three tasks from the ready pose: the two shelves and the table to the left.
std::vector<SynthTask> three_tasks() {
  std::vector<SynthTask> t = cupboard_tasks();
  SynthTask side;
  side.name = "left_table";
  side.goal_min_m = {0.40, 0.30, 0.15};
  side.goal_max_m = {0.45, 0.35, 0.18};
  side.entry_x_m = 0.50;
  t.push_back(side);
  return t;
}

struct Labelled {
  std::vector<Series> series;
  std::vector<int> truth;
};

Labelled make_demos(std::uint64_t seed, int per_task, int outliers, const std::vector<SynthTask>& tasks) {
  SynthOptions o;
  o.tasks = tasks;
  o.per_task = per_task;
  o.outliers = outliers;
  o.seed = seed;
  Labelled out;
  const std::vector<Demonstration> demos = synthesize_demos(o);
  for (std::size_t i = 0; i < demos.size(); ++i) {
    out.series.push_back(resample_by_phase(demos[i], TrainOptions::kDefaultSamples).position_m);
    out.truth.push_back(static_cast<int>(i) / per_task);  // outliers get labels ≥ task count
  }
  return out;
}

// Every cluster holds one true label only, and every true label one cluster.
void expect_exact_recovery(const std::vector<int>& labels, const std::vector<int>& truth, std::uint64_t seed) {
  std::map<int, std::set<int>> truth_in_cluster, cluster_of_truth;
  for (std::size_t i = 0; i < labels.size(); ++i) {
    truth_in_cluster[labels[i]].insert(truth[i]);
    cluster_of_truth[truth[i]].insert(labels[i]);
  }
  for (const auto& [c, t] : truth_in_cluster) EXPECT_EQ(t.size(), 1u) << "seed " << seed << ": cluster " << c << " is impure";
  for (const auto& [t, c] : cluster_of_truth) EXPECT_EQ(c.size(), 1u) << "seed " << seed << ": task " << t << " is split";
}

TEST(Clustering, RecoversThreeTasksWithFullPurityOverTwentySeeds) {
  TrainOptions o;
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    Labelled d = make_demos(seed, 10, 0, three_tasks());
    const ClusterOutcome c = cluster_series(d.series, o);
    EXPECT_EQ(*std::max_element(c.labels.begin(), c.labels.end()), 2) << "seed " << seed;
    expect_exact_recovery(c.labels, d.truth, seed);
  }
}

TEST(Clustering, PutsAnOutlierOnItsOwn) {
  TrainOptions o;
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    Labelled d = make_demos(100 + seed, 10, 1, three_tasks());
    const ClusterOutcome c = cluster_series(d.series, o);
    EXPECT_EQ(*std::max_element(c.labels.begin(), c.labels.end()), 3) << "seed " << seed;
    expect_exact_recovery(c.labels, d.truth, seed);
    const int outlier_label = c.labels.back();
    EXPECT_EQ(std::count(c.labels.begin(), c.labels.end(), outlier_label), 1);
  }
}

TEST(Clustering, KeepsOneTaskTogether) {
  TrainOptions o;
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    Labelled d = make_demos(200 + seed, 12, 0, {cupboard_tasks()[1]});
    const ClusterOutcome c = cluster_series(d.series, o);
    EXPECT_EQ(*std::max_element(c.labels.begin(), c.labels.end()), 0) << "seed " << seed;
  }
}

TEST(Clustering, OverridesFixTheCountOrTheHeight) {
  Labelled d = make_demos(7, 6, 0, three_tasks());
  TrainOptions o;
  o.cut = CutMode::clusters;
  o.clusters = 2;
  ClusterOutcome c = cluster_series(d.series, o);
  EXPECT_EQ(*std::max_element(c.labels.begin(), c.labels.end()), 1);
  EXPECT_EQ(c.distances.cap_m, kInfinity);  // the height is unknown beforehand: nothing pruned

  o.cut = CutMode::distance;
  o.cut_distance_m = 10.0;
  c = cluster_series(d.series, o);
  EXPECT_EQ(*std::max_element(c.labels.begin(), c.labels.end()), 0);
  o.cut_distance_m = 1e-6;
  c = cluster_series(d.series, o);
  EXPECT_EQ(*std::max_element(c.labels.begin(), c.labels.end()), 17);
}

}  // namespace
}  // namespace pvg::host::train
