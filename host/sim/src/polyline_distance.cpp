#include "pvg/host/polyline_distance.hpp"

#include <cmath>

namespace pvg::host {
namespace {

// A run is skipped only when its bound beats the best by far more than rounding: the
// computed squared distances are within a few ulps of the true ones, so a skipped
// segment's computed value is above the best as well.
constexpr double kSkipMargin = 1e-9;  // relative, on distances
constexpr double kSkipSlackM = 1e-12;

}  // namespace

PolylineDistance::PolylineDistance(std::vector<Vec3<double>> points) : points_(std::move(points)) {
  const std::size_t segments = points_.size() < 2 ? 0 : points_.size() - 1;
  for (std::size_t first = 0; first < segments; first += kRun) {
    const std::size_t last = std::min(first + kRun, segments);  // the run's last point
    Vec3<double> lo = points_[first], hi = points_[first];
    for (std::size_t i = first; i <= last; ++i) {
      lo = lo.cwiseMin(points_[i]);
      hi = hi.cwiseMax(points_[i]);
    }
    Run r{0.5 * (lo + hi), 0.0};
    for (std::size_t i = first; i <= last; ++i) r.radius_m = std::max(r.radius_m, (points_[i] - r.centre).norm());
    r.radius_m = r.radius_m * (1 + kSkipMargin) + kSkipSlackM;  // the sphere holds the run's hull
    runs_.push_back(r);
  }
}

double PolylineDistance::run_min2(std::size_t run, const Vec3<double>& p, double best2) const {
  const std::size_t first = run * kRun, end = std::min(first + kRun, points_.size() - 1);
  for (std::size_t i = first; i < end; ++i) {
    best2 = std::min(best2, segment_distance2(points_[i], points_[i + 1] - points_[i], p));
  }
  return best2;
}

double PolylineDistance::distance(const Vec3<double>& p) const {
  if (runs_.empty()) return std::sqrt(1e300);
  const std::size_t start = last_run_ < runs_.size() ? last_run_ : 0;
  double best2 = run_min2(start, p, 1e300);
  std::size_t best_run = start;
  for (std::size_t k = 0; k < runs_.size(); ++k) {
    if (k == start) continue;
    const Run& r = runs_[k];
    const double gap_m = (p - r.centre).norm() - r.radius_m;  // no point of the run is nearer
    if (gap_m > 0 && gap_m > std::sqrt(best2) * (1 + kSkipMargin) + kSkipSlackM) continue;
    const double m = run_min2(k, p, best2);
    if (m < best2) {
      best2 = m;
      best_run = k;
    }
  }
  last_run_ = best_run;
  return std::sqrt(best2);
}

double PolylineDistance::distance_brute_force(const Vec3<double>& p) const {
  double best2 = 1e300;
  for (std::size_t i = 0; i + 1 < points_.size(); ++i) {
    best2 = std::min(best2, segment_distance2(points_[i], points_[i + 1] - points_[i], p));
  }
  return std::sqrt(best2);
}

}  // namespace pvg::host
