#include "pvg/host/train/cupboard_synth.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "pvg/host/train/error.hpp"
#include "pvg/host/train/random.hpp"

namespace pvg::host::train {
namespace {

// How much a person varies between demonstrations (all ranges uniform unless σ).
constexpr double kStartSigmaM = 0.008;            // where the hand starts, per axis
constexpr double kEntryBackMinM = 0.01, kEntryBackMaxM = 0.06;  // goal height reached this far before the front
constexpr double kEntrySigmaM = 0.008;
constexpr double kLevelRunM = 0.05;               // level stretch before the entry point
constexpr double kBowSigmaM = 0.02;               // sideways/vertical bow of the path's first half
constexpr double kDurationMinS = 2.5, kDurationMaxS = 4.0;
constexpr double kPauseMinS = 0.1, kPauseMaxS = 0.4;  // still before and after the motion
constexpr double kWarpMax = 0.4;                  // skew of the speed profile (earlier / later peak)
constexpr double kTremorMinM = 0.0002, kTremorMaxM = 0.0008;
constexpr double kTremorMinHz = 3.0, kTremorMaxHz = 8.0;
constexpr double kNoiseSigmaM = 0.0003;           // sensor noise per sample and axis
constexpr double kJitterFraction = 0.2;           // of the sample period
constexpr double kClockOffsetMaxS = 100.0;        // recordings start at arbitrary clock values

double min_jerk(double u) {
  u = std::clamp(u, 0.0, 1.0);
  return u * u * u * (10 - 15 * u + 6 * u * u);
}

// Catmull–Rom spline through the waypoints, parametrised by u ∈ [0, 1] in proportion to
// the chord lengths, so equal steps of u cover roughly equal distances.
class Path {
 public:
  explicit Path(std::vector<Eigen::Vector3d> points) : p_(std::move(points)) {
    knots_.push_back(0);
    for (std::size_t i = 1; i < p_.size(); ++i) knots_.push_back(knots_.back() + (p_[i] - p_[i - 1]).norm());
    for (double& k : knots_) k /= knots_.back();
  }
  Eigen::Vector3d at(double u) const {
    u = std::clamp(u, 0.0, 1.0);
    std::size_t seg = 0;
    while (seg + 2 < p_.size() && u > knots_[seg + 1]) ++seg;
    const double local = (u - knots_[seg]) / (knots_[seg + 1] - knots_[seg]);
    const Eigen::Vector3d p0 = seg == 0 ? Eigen::Vector3d(2 * p_[0] - p_[1]) : p_[seg - 1];
    const Eigen::Vector3d& p1 = p_[seg];
    const Eigen::Vector3d& p2 = p_[seg + 1];
    const Eigen::Vector3d p3 = seg + 2 < p_.size() ? p_[seg + 2] : Eigen::Vector3d(2 * p2 - p1);
    const double t = local, t2 = t * t, t3 = t2 * t;
    return 0.5 * ((2 * p1) + (-p0 + p2) * t + (2 * p0 - 5 * p1 + 4 * p2 - p3) * t2 + (-p0 + 3 * p1 - 3 * p2 + p3) * t3);
  }

 private:
  std::vector<Eigen::Vector3d> p_;
  std::vector<double> knots_;
};

Eigen::Vector3d uniform_in(Rng& rng, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  return {rng.uniform(lo.x(), hi.x()), rng.uniform(lo.y(), hi.y()), rng.uniform(lo.z(), hi.z())};
}

Demonstration one_demo(const SynthTask& task, const CupboardGeometry& geo, double rate_hz, Rng& rng,
                       const std::string& name) {
  const Eigen::Vector3d start = geo.ready_tool_m + Eigen::Vector3d(rng.normal(0, kStartSigmaM), rng.normal(0, kStartSigmaM),
                                                                   rng.normal(0, kStartSigmaM));
  const Eigen::Vector3d goal = uniform_in(rng, task.goal_min_m, task.goal_max_m);
  const double entry_x = std::min(task.entry_x_m, goal.x()) - rng.uniform(kEntryBackMinM, kEntryBackMaxM);
  // The hand levels out at (or a little above) the goal height before the front and
  // slides in: the held object never dips below the shelf surface.
  const Eigen::Vector3d entry(std::max(entry_x, start.x() + 0.10), goal.y() + rng.normal(0, kEntrySigmaM),
                              goal.z() + std::fabs(rng.normal(0, kEntrySigmaM)));
  const Eigen::Vector3d level(entry.x() - kLevelRunM, entry.y(), entry.z());
  const Eigen::Vector3d via = 0.5 * (start + level) + Eigen::Vector3d(rng.normal(0, kBowSigmaM),
                                                                       rng.normal(0, kBowSigmaM),
                                                                       rng.normal(0, kBowSigmaM));
  const Path path({start, via, level, entry, goal});

  const double duration = rng.uniform(kDurationMinS, kDurationMaxS);
  const double pause_before = rng.uniform(kPauseMinS, kPauseMaxS);
  const double pause_after = rng.uniform(kPauseMinS, kPauseMaxS);
  const double warp = rng.uniform(-kWarpMax, kWarpMax);
  std::array<double, 6> amp{}, freq{}, phase{};
  for (std::size_t k = 0; k < amp.size(); ++k) {
    amp[k] = rng.uniform(kTremorMinM, kTremorMaxM);
    freq[k] = rng.uniform(kTremorMinHz, kTremorMaxHz);
    phase[k] = rng.uniform(0, 2 * std::numbers::pi);
  }
  const double clock0 = std::round(rng.uniform(0, kClockOffsetMaxS) * 1e3) / 1e3;

  Demonstration d;
  d.name = name;
  const double total = pause_before + duration + pause_after;
  const double dt = 1.0 / rate_hz;
  const auto count = static_cast<std::size_t>(std::floor(total * rate_hz)) + 1;
  for (std::size_t i = 0; i < count; ++i) {
    const double t = static_cast<double>(i) * dt + (i == 0 ? 0.0 : rng.uniform(-kJitterFraction, kJitterFraction) * dt);
    const double tau = std::clamp((t - pause_before) / duration, 0.0, 1.0);
    // Skewed time: dw/dτ = 1 + warp·cos(2πτ) > 0, so the motion still only moves forward.
    const double warped = tau + warp * std::sin(2 * std::numbers::pi * tau) / (2 * std::numbers::pi);
    Eigen::Vector3d p = path.at(min_jerk(warped));
    for (int a = 0; a < 3; ++a) {
      const auto k0 = static_cast<std::size_t>(2 * a);
      p(a) += amp[k0] * std::sin(2 * std::numbers::pi * freq[k0] * t + phase[k0]) +
              amp[k0 + 1] * std::sin(2 * std::numbers::pi * freq[k0 + 1] * t + phase[k0 + 1]) +
              rng.normal(0, kNoiseSigmaM);
    }
    d.time_s.push_back(clock0 + t);
    d.position_m.push_back(p);
  }
  return d;
}

std::string numbered(const std::string& stem, int k) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "_%02d", k);
  return stem + buf;
}

}  // namespace

std::vector<SynthTask> cupboard_tasks(const CupboardGeometry& g) {
  const auto shelf = [&](const char* name, double z) {
    SynthTask t;
    t.name = name;
    t.goal_min_m = {g.goal_x_min_m, g.goal_y_min_m, z};
    t.goal_max_m = {g.goal_x_max_m, g.goal_y_max_m, z};
    t.entry_x_m = g.front_x_m;
    return t;
  };
  return {shelf("lower_shelf", g.lower_goal_z_m), shelf("upper_shelf", g.upper_goal_z_m)};
}

SynthTask stray_task(const CupboardGeometry& g) {
  SynthTask t;
  t.name = "outlier";
  t.goal_min_m = {0.30, -0.40, 0.12};
  t.goal_max_m = {0.45, -0.30, 0.20};
  t.entry_x_m = g.front_x_m;
  return t;
}

std::vector<Demonstration> synthesize_demos(const SynthOptions& o) {
  if (o.per_task < 1 || o.per_task > 99) throw TrainError("--per-task " + std::to_string(o.per_task) + ": 1..99");
  if (o.outliers < 0 || o.outliers > 99) throw TrainError("--outliers " + std::to_string(o.outliers) + ": 0..99");
  if (!(o.rate_hz >= 10 && o.rate_hz <= 10000)) throw TrainError("--rate " + std::to_string(o.rate_hz) + ": 10..10000 Hz");
  Rng rng(o.seed);
  std::vector<Demonstration> out;
  for (const SynthTask& task : o.tasks) {
    for (int k = 1; k <= o.per_task; ++k) out.push_back(one_demo(task, o.geometry, o.rate_hz, rng, numbered(task.name, k)));
  }
  const SynthTask stray = stray_task(o.geometry);
  for (int k = 1; k <= o.outliers; ++k) out.push_back(one_demo(stray, o.geometry, o.rate_hz, rng, numbered(stray.name, k)));
  return out;
}

}  // namespace pvg::host::train
