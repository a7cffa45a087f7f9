#include "pvg/host/train/clustering.hpp"

#include <algorithm>
#include <limits>
#include <numeric>
#include <stdexcept>

namespace pvg::host::train {

const char* linkage_name(Linkage l) {
  switch (l) {
    case Linkage::average: return "average";
    case Linkage::complete: return "complete";
    case Linkage::single: return "single";
  }
  return "?";
}

bool parse_linkage(const std::string& name, Linkage& out) {
  for (const Linkage l : {Linkage::average, Linkage::complete, Linkage::single}) {
    if (name == linkage_name(l)) {
      out = l;
      return true;
    }
  }
  return false;
}

Dendrogram agglomerate(const DistanceMatrix& d, Linkage linkage) {
  const std::size_t n = d.size;
  Dendrogram tree;
  tree.leaves = n;
  if (n < 2) return tree;
  // Active clusters in slots 0…n−1; slot i holds cluster id[i] with size[i] members.
  std::vector<double> dist(d.distance_m);
  std::vector<std::size_t> id(n), size(n, 1);
  std::iota(id.begin(), id.end(), std::size_t{0});
  std::vector<bool> active(n, true);
  for (std::size_t step = 0; step + 1 < n; ++step) {
    std::size_t best_a = 0, best_b = 0;
    double best = std::numeric_limits<double>::infinity();
    bool found = false;
    for (std::size_t a = 0; a < n; ++a) {
      if (!active[a]) continue;
      for (std::size_t b = a + 1; b < n; ++b) {
        if (!active[b]) continue;
        const double v = dist[a * n + b];
        // Lowest height; on ties the pair of lowest cluster ids, so order is reproducible.
        const bool better = !found || v < best ||
                            (v == best && std::minmax(id[a], id[b]) < std::minmax(id[best_a], id[best_b]));
        if (better) {
          found = true;
          best = v;
          best_a = a;
          best_b = b;
        }
      }
    }
    Merge m;
    m.a = std::min(id[best_a], id[best_b]);
    m.b = std::max(id[best_a], id[best_b]);
    m.height_m = best;
    m.size = size[best_a] + size[best_b];
    tree.merges.push_back(m);
    // Lance–Williams update into slot best_a.
    for (std::size_t c = 0; c < n; ++c) {
      if (!active[c] || c == best_a || c == best_b) continue;
      const double da = dist[best_a * n + c], db = dist[best_b * n + c];
      double v = 0;
      switch (linkage) {
        case Linkage::average:
          v = (static_cast<double>(size[best_a]) * da + static_cast<double>(size[best_b]) * db) /
              static_cast<double>(m.size);
          break;
        case Linkage::complete: v = std::max(da, db); break;
        case Linkage::single: v = std::min(da, db); break;
      }
      dist[best_a * n + c] = dist[c * n + best_a] = v;
    }
    active[best_b] = false;
    size[best_a] = m.size;
    id[best_a] = n + step;
  }
  return tree;
}

namespace {

// Labels from the first `kept` merges, renumbered by first member.
std::vector<int> labels_from(const Dendrogram& tree, std::size_t kept) {
  const std::size_t n = tree.leaves;
  std::vector<std::size_t> parent(n + tree.merges.size());
  std::iota(parent.begin(), parent.end(), std::size_t{0});
  for (std::size_t k = 0; k < kept; ++k) {
    parent[tree.merges[k].a] = n + k;
    parent[tree.merges[k].b] = n + k;
  }
  std::vector<int> labels(n, -1);
  std::vector<int> root_label(parent.size(), -1);
  int next = 0;
  for (std::size_t i = 0; i < n; ++i) {
    std::size_t r = i;
    while (parent[r] != r) r = parent[r];
    if (root_label[r] < 0) root_label[r] = next++;
    labels[i] = root_label[r];
  }
  return labels;
}

}  // namespace

std::vector<int> cut_at_height(const Dendrogram& tree, double h_m) {
  std::size_t kept = 0;
  while (kept < tree.merges.size() && tree.merges[kept].height_m <= h_m) ++kept;
  return labels_from(tree, kept);
}

std::vector<int> cut_into_clusters(const Dendrogram& tree, std::size_t k) {
  if (k < 1 || k > tree.leaves) throw std::invalid_argument("cut_into_clusters: k outside 1..leaves");
  return labels_from(tree, tree.leaves - k);
}

double median(std::vector<double> values) {
  if (values.empty()) return 0;
  std::sort(values.begin(), values.end());
  const std::size_t mid = values.size() / 2;
  return values.size() % 2 == 1 ? values[mid] : 0.5 * (values[mid - 1] + values[mid]);
}

double automatic_cut_height(const std::vector<double>& nearest_neighbour_m, const AutoCut& rule) {
  return rule.factor * std::max(median(nearest_neighbour_m), rule.spread_floor_m);
}

}  // namespace pvg::host::train
