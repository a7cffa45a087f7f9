#include "pvg/host/train/dtw.hpp"

#include <algorithm>
#include <cmath>
#include <deque>
#include <stdexcept>

namespace pvg::host::train {
namespace {

// One DP pass over K lanes. Rows follow the query; a row's band cells are stored at
// p = j − i + w + 1 (1…2w+1), so the cell above is prev[p + 1], the diagonal prev[p] and
// the left neighbour cur[p − 1]; slots 0 and 2w+2 stay +inf as the band's border.
// `targets` is interleaved: coordinate d of sample j of lane l at [(3j + d)·K + l].
template <int K>
void dtw_kernel(const double* query, std::size_t n, const double* targets, std::size_t m, std::size_t w,
                const double* abandon_above, const double* const* remaining, double* out) {
  const std::size_t width = 2 * w + 1;
  thread_local std::vector<double> scratch;
  scratch.assign(2 * (width + 2) * K, kInfinity);
  double* prev = scratch.data();
  double* cur = prev + (width + 2) * K;
  for (int l = 0; l < K; ++l) prev[(w + 1) * K + static_cast<std::size_t>(l)] = 0.0;  // D(−1,−1) = 0

  bool abandoning = false;
  bool dead[K];
  for (int l = 0; l < K; ++l) {
    dead[l] = false;
    abandoning = abandoning || abandon_above[l] < kInfinity;
  }

  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t j_lo = i > w ? i - w : 0;
    const std::size_t j_hi = std::min(m - 1, i + w);
    const std::size_t p_lo = j_lo + w + 1 - i;
    const std::size_t p_hi = j_hi + w + 1 - i;
    for (std::size_t p = 1; p < p_lo; ++p)
      for (int l = 0; l < K; ++l) cur[p * K + static_cast<std::size_t>(l)] = kInfinity;
    for (std::size_t p = p_hi + 1; p <= width; ++p)
      for (int l = 0; l < K; ++l) cur[p * K + static_cast<std::size_t>(l)] = kInfinity;

    const double qx = query[3 * i], qy = query[3 * i + 1], qz = query[3 * i + 2];
    double row_min[K];
    for (int l = 0; l < K; ++l) row_min[l] = kInfinity;
    const double* c = targets + 3 * j_lo * K;
    for (std::size_t p = p_lo; p <= p_hi; ++p, c += 3 * K) {
      double* cell = cur + p * K;
      const double* up = prev + (p + 1) * K;
      const double* diag = prev + p * K;
      const double* left = cur + (p - 1) * K;
      for (int l = 0; l < K; ++l) {
        const double dx = qx - c[l];
        const double dy = qy - c[K + l];
        const double dz = qz - c[2 * K + l];
        const double cost = dx * dx + dy * dy + dz * dz;
        const double best = std::min(std::min(up[l], diag[l]), left[l]);
        const double v = cost + best;
        cell[l] = v;
        row_min[l] = std::min(row_min[l], v);
      }
    }
    if (abandoning) {
      bool all_dead = true;
      for (int l = 0; l < K; ++l) {
        const double rest = remaining != nullptr && remaining[l] != nullptr ? remaining[l][i + 1] : 0.0;
        if (row_min[l] + rest > abandon_above[l]) dead[l] = true;
        all_dead = all_dead && dead[l];
      }
      if (all_dead) {
        for (int l = 0; l < K; ++l) out[l] = kInfinity;
        return;
      }
    }
    std::swap(prev, cur);
  }
  const std::size_t p_end = (m - 1) + w + 1 - (n - 1);
  for (int l = 0; l < K; ++l) out[l] = dead[l] ? kInfinity : prev[p_end * K + static_cast<std::size_t>(l)];
}

void check_lengths(std::size_t n, std::size_t m) {
  if (n == 0 || m == 0) throw std::invalid_argument("dtw: empty series");
}

}  // namespace

std::size_t effective_window(std::size_t n, std::size_t m, std::size_t window) {
  const std::size_t diff = n > m ? n - m : m - n;
  const std::size_t full = std::max(n, m);
  return std::min(std::max(window, diff), full);
}

std::size_t window_for_fraction(std::size_t length, double fraction) {
  if (!(fraction >= 0.0 && fraction <= 1.0)) throw std::invalid_argument("dtw: band fraction outside [0, 1]");
  return static_cast<std::size_t>(std::ceil(fraction * static_cast<double>(length)));
}

double dtw_cost(const Series& a, const Series& b, std::size_t window, double abandon_above,
                const double* remaining_bound) {
  check_lengths(a.size(), b.size());
  double out = 0;
  const double* rest[1] = {remaining_bound};
  dtw_kernel<1>(a.front().data(), a.size(), b.front().data(), b.size(), effective_window(a.size(), b.size(), window),
                &abandon_above, rest, &out);
  return out;
}

void dtw_cost_lanes(const Series& query, const Series* const* targets, int count, std::size_t window,
                    const double* abandon_above, const double* const* remaining_bound, double* cost_out) {
  if (count < 1 || count > kDtwLanes) throw std::invalid_argument("dtw_cost_lanes: 1..kDtwLanes targets");
  const std::size_t m = targets[0]->size();
  check_lengths(query.size(), m);
  for (int l = 1; l < count; ++l) {
    if (targets[l]->size() != m) throw std::invalid_argument("dtw_cost_lanes: targets of different lengths");
  }
  if (count == 1) {
    cost_out[0] = dtw_cost(query, *targets[0], window, abandon_above[0],
                           remaining_bound != nullptr ? remaining_bound[0] : nullptr);
    return;
  }
  // Unused lanes repeat lane 0 and are dropped.
  constexpr auto K = static_cast<std::size_t>(kDtwLanes);
  thread_local std::vector<double> interleaved;
  interleaved.resize(3 * m * K);
  double thresholds[kDtwLanes];
  const double* rest[kDtwLanes];
  for (std::size_t l = 0; l < K; ++l) {
    const int src = l < static_cast<std::size_t>(count) ? static_cast<int>(l) : 0;
    const double* t = targets[src]->front().data();
    for (std::size_t k = 0; k < 3 * m; ++k) interleaved[k * K + l] = t[k];
    thresholds[l] = abandon_above[src];
    rest[l] = remaining_bound != nullptr ? remaining_bound[src] : nullptr;
  }
  double out[kDtwLanes];
  dtw_kernel<kDtwLanes>(query.front().data(), query.size(), interleaved.data(), m,
                        effective_window(query.size(), m, window), thresholds, rest, out);
  for (int l = 0; l < count; ++l) cost_out[l] = out[l];
}

Envelope make_envelope(const Series& s, std::size_t window) {
  // Sliding-window minimum and maximum with monotonic deques, O(n) per coordinate.
  const std::size_t n = s.size();
  Envelope env;
  env.lower.resize(n);
  env.upper.resize(n);
  for (int d = 0; d < 3; ++d) {
    std::deque<std::size_t> lo, hi;
    std::size_t next = 0;  // next sample to enter the window
    for (std::size_t i = 0; i < n; ++i) {
      const std::size_t last = std::min(n - 1, i + window);
      for (; next <= last; ++next) {
        while (!lo.empty() && s[lo.back()](d) >= s[next](d)) lo.pop_back();
        lo.push_back(next);
        while (!hi.empty() && s[hi.back()](d) <= s[next](d)) hi.pop_back();
        hi.push_back(next);
      }
      const std::size_t first = i > window ? i - window : 0;
      while (lo.front() < first) lo.pop_front();
      while (hi.front() < first) hi.pop_front();
      env.lower[i](d) = s[lo.front()](d);
      env.upper[i](d) = s[hi.front()](d);
    }
  }
  return env;
}

double lb_keogh(const Series& q, const Envelope& env, double* per_row) {
  if (q.size() != env.lower.size()) throw std::invalid_argument("lb_keogh: series and envelope differ in length");
  double sum = 0;
  for (std::size_t i = 0; i < q.size(); ++i) {
    double row = 0;
    for (int d = 0; d < 3; ++d) {
      const double v = q[i](d);
      const double over = v - env.upper[i](d);
      const double under = env.lower[i](d) - v;
      if (over > 0) row += over * over;
      else if (under > 0) row += under * under;
    }
    if (per_row != nullptr) per_row[i] = row;
    sum += row;
  }
  return sum;
}

}  // namespace pvg::host::train
