// Multivariate dynamic time warping over 3-D paths (docs/training.md, "Distances").
// Local cost: squared Euclidean distance |a_i − b_j|² [m²]; the DTW cost is its sum along
// the cheapest warping path with steps (1,0), (0,1), (1,1), restricted to a Sakoe–Chiba
// band |i − j| ≤ w. Early abandoning stops a computation once the cost is proven above a
// threshold; LB_Keogh bounds the cost from below without computing it.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <limits>
#include <vector>

namespace pvg::host::train {

using Series = std::vector<Eigen::Vector3d>;

inline constexpr double kInfinity = std::numeric_limits<double>::infinity();

// The band for series of lengths n and m: w, widened to |n − m| so the end cell is
// inside it. A window ≥ max(n, m) is the full matrix.
std::size_t effective_window(std::size_t n, std::size_t m, std::size_t window);

// ⌈fraction · length⌉ cells, fraction in [0, 1].
std::size_t window_for_fraction(std::size_t length, double fraction);

// The DTW cost Σ|a_i − b_j|² [m²]. If the cost is proven larger than `abandon_above`
// the computation stops and +inf is returned. `remaining_bound`, when given, holds
// n + 1 values: remaining_bound[i] ≤ the cost any path pays in rows i…n−1 (from
// lb_keogh's per-row terms, suffix-summed; remaining_bound[n] = 0); it sharpens the test.
double dtw_cost(const Series& a, const Series& b, std::size_t window, double abandon_above = kInfinity,
                const double* remaining_bound = nullptr);

// Up to kDtwLanes targets of one length against one query in a single pass (the lanes
// run in lock step, which hides the latency of the row recurrence). Each lane's result
// is bit-identical to dtw_cost on that pair. `abandon_above` and `remaining_bound` are
// per lane (remaining_bound may be null, or hold null entries).
inline constexpr int kDtwLanes = 4;
void dtw_cost_lanes(const Series& query, const Series* const* targets, int count, std::size_t window,
                    const double* abandon_above, const double* const* remaining_bound, double* cost_out);

// Per-coordinate running minimum and maximum of a series over ±window samples.
struct Envelope {
  std::vector<Eigen::Vector3d> lower, upper;
};
Envelope make_envelope(const Series& s, std::size_t window);

// LB_Keogh for the multivariate case: Σ_i (distance² from q_i to the box [lower_i,
// upper_i]) ≤ dtw_cost(q, c, window) when q and c have the same length and `env` is
// make_envelope(c, window). With `per_row`, row i's term is stored there.
double lb_keogh(const Series& q, const Envelope& env, double* per_row = nullptr);

}  // namespace pvg::host::train
