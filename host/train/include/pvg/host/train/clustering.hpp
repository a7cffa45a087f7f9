// Agglomerative hierarchical clustering of demonstrations on their DTW distances, and
// the cut of the tree into tasks (docs/training.md, "Clustering").
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "pvg/host/train/distance_matrix.hpp"

namespace pvg::host::train {

enum class Linkage { average, complete, single };
const char* linkage_name(Linkage l);
bool parse_linkage(const std::string& name, Linkage& out);

// Merge k joins clusters a and b (ids < leaves are demonstrations, leaves + k' is the
// cluster made by merge k') at `height_m`, giving `size` members. Heights never
// decrease (the three linkages are monotone); ties break towards the lowest ids.
struct Merge {
  std::size_t a = 0, b = 0;
  double height_m = 0;
  std::size_t size = 0;
};

struct Dendrogram {
  std::size_t leaves = 0;
  std::vector<Merge> merges;  // leaves − 1 of them
};

Dendrogram agglomerate(const DistanceMatrix& d, Linkage linkage);

// Cluster label of each leaf, numbered 0, 1, … in order of each cluster's first member.
// cut_at_height keeps every merge at or below h_m; cut_into_clusters undoes the last
// k − 1 merges (1 ≤ k ≤ leaves).
std::vector<int> cut_at_height(const Dendrogram& tree, double h_m);
std::vector<int> cut_into_clusters(const Dendrogram& tree, std::size_t k);

// The automatic cut (docs/training.md): h* = factor · max(median nearest-neighbour
// distance, floor). Demonstrations of one task lie within a few times the typical
// nearest-neighbour spacing of each other; different tasks, and outliers, lie beyond.
struct AutoCut {
  static constexpr double kDefaultFactor = 4.0;
  static constexpr double kSpreadFloorM = 0.002;  // below sensor noise: treat as this
  double factor = kDefaultFactor;
  double spread_floor_m = kSpreadFloorM;
};
double median(std::vector<double> values);
double automatic_cut_height(const std::vector<double>& nearest_neighbour_m, const AutoCut& rule);

}  // namespace pvg::host::train
