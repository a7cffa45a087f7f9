// The distance from a point to a polyline (a guide's mean path, the person's intended
// path), asked every control cycle. It gives exactly the number the brute-force search
// over every segment gives — the minimum over segments is the same minimum — but visits
// only the segments that can hold it: the segments are grouped in runs, each run bounded
// by a sphere, and a run whose sphere is farther than the best distance found so far is
// skipped. The search starts at the run that held the last answer, since the tool moves
// little between cycles; that memory changes how fast, never what, distance() answers,
// but it makes one object unfit for concurrent use (each episode has its own).
#pragma once

#include <algorithm>
#include <cstddef>
#include <vector>

#include "pvg/math/linalg.hpp"

namespace pvg::host {

// Squared distance from p to segment [a, a + ab], the one formula both searches use.
inline double segment_distance2(const Vec3<double>& a, const Vec3<double>& ab, const Vec3<double>& p) {
  const double len2 = ab.squaredNorm();
  const double s = len2 > 0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (a + s * ab - p).squaredNorm();
}

class PolylineDistance {
 public:
  PolylineDistance() = default;
  explicit PolylineDistance(std::vector<Vec3<double>> points);

  // min over segments of segment_distance2, square-rooted; 1e150 (√1e300) for fewer than
  // two points, as the brute-force search starts from 1e300.
  double distance(const Vec3<double>& p) const;
  // The same by visiting every segment (for tests and the benchmark's comparison).
  double distance_brute_force(const Vec3<double>& p) const;

  const std::vector<Vec3<double>>& points() const { return points_; }

 private:
  static constexpr std::size_t kRun = 8;  // segments per bounding sphere
  struct Run {
    Vec3<double> centre;
    double radius_m;
  };
  double run_min2(std::size_t run, const Vec3<double>& p, double best2) const;

  std::vector<Vec3<double>> points_;
  std::vector<Run> runs_;
  mutable std::size_t last_run_ = 0;  // where the last answer was: searched first
};

}  // namespace pvg::host
