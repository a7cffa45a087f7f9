#include "pvg/host/train/trim.hpp"

namespace pvg::host::train {

StillTrim find_still_ends(const Demonstration& demo, double radius_m) {
  const std::size_t n = demo.position_m.size();
  StillTrim t;
  t.last = n == 0 ? 0 : n - 1;
  if (radius_m <= 0 || n < 3) return t;
  const double r2 = radius_m * radius_m;
  const Eigen::Vector3d& start = demo.position_m.front();
  const Eigen::Vector3d& end = demo.position_m.back();
  std::size_t first = 0;
  while (first + 1 < n && (demo.position_m[first + 1] - start).squaredNorm() <= r2) ++first;
  std::size_t last = n - 1;
  while (last > first + 1 && (demo.position_m[last - 1] - end).squaredNorm() <= r2) --last;
  if (last <= first) return t;  // never left the radius: nothing to tell motion from rest by
  t.first = first;
  t.last = last;
  t.trimmed_start_s = demo.time_s[first] - demo.time_s.front();
  t.trimmed_end_s = demo.time_s.back() - demo.time_s[last];
  return t;
}

Demonstration trimmed(const Demonstration& demo, const StillTrim& trim) {
  Demonstration out;
  out.name = demo.name;
  out.source = demo.source;
  out.first_line = demo.first_line;  // where the recording starts, for messages
  const auto b = static_cast<std::ptrdiff_t>(trim.first), e = static_cast<std::ptrdiff_t>(trim.last) + 1;
  out.time_s.assign(demo.time_s.begin() + b, demo.time_s.begin() + e);
  out.position_m.assign(demo.position_m.begin() + b, demo.position_m.begin() + e);
  return out;
}

}  // namespace pvg::host::train
