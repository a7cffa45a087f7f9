#include "pvg/host/person.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <stdexcept>

namespace pvg::host {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kEntryBeforeFrontM = 0.035;  // the goal height is reached this far before the front
constexpr double kLevelRunM = 0.05;           // and held level for this long before that
constexpr double kPushRampFraction = 0.3;     // of the duration, for the push-away offset
constexpr double kSecondMoveExtraS = 0.4;     // a changed intention takes this much longer
constexpr int kPathSamples = 400;

double min_jerk(double u) {
  u = std::clamp(u, 0.0, 1.0);
  return u * u * u * (10 - 15 * u + 6 * u * u);
}

// A seeded source that gives the same numbers on every platform (std distributions do not).
class Draw {
 public:
  explicit Draw(std::uint64_t seed) : rng_(seed) {}
  double uniform(double lo, double hi) {
    const double u = static_cast<double>(rng_() >> 11) * 0x1.0p-53;
    return lo + (hi - lo) * u;
  }
  double normal() {  // Box–Muller
    const double u1 = uniform(1e-300, 1.0), u2 = uniform(0.0, 1.0);
    return std::sqrt(-2 * std::log(u1)) * std::cos(2 * kPi * u2);
  }

 private:
  std::mt19937_64 rng_;
};

// A person's own way of doing a task (PersonParams::path_spread_m): where on the shelf,
// how high the object is carried in, how the approach bows.
struct WayStyle {
  double goal_dx = 0, goal_dy = 0, carry_dz = 0, bow_y = 0, bow_z = 0;
};

constexpr double kMaxGoalOffsetM = 0.02;  // the spot stays on the shelf's goal area
constexpr std::uint64_t kStyleStream = 0x7374796c65ULL;  // "style": draws apart from the episode's others

std::vector<Vec3<double>> way_points(const Vec3<double>& from, const PersonTask& task, const WayStyle& w = {}) {
  const Vec3<double> goal = task.goal_m + Vec3<double>(w.goal_dx, w.goal_dy, 0.0);
  const double entry_x = std::min(task.entry_x_m, goal.x()) - kEntryBeforeFrontM;
  const Vec3<double> entry(entry_x, goal.y(), goal.z() + w.carry_dz);
  const Vec3<double> level(std::max(entry_x - kLevelRunM, from.x() + 0.02), goal.y(), goal.z() + w.carry_dz);
  const Vec3<double> middle = 0.5 * (from + level) + Vec3<double>(0.0, w.bow_y, w.bow_z);
  return {from, middle, level, entry, goal};
}

Vec3<double> cap(const Vec3<double>& v, double limit) {
  const double n = v.norm();
  return n > limit ? Vec3<double>(v * (limit / n)) : v;
}

}  // namespace

std::vector<PersonTask> cupboard_person_tasks(const CupboardSpec& c, const HeldObjectSpec& o) {
  const double x = c.front_x_m + 0.125, y = c.centre_y_m + 0.025;
  PersonTask lower{"lower_shelf", {x, y, c.board_top_z_m[0] + o.half_size_m[2] + 0.02}, c.front_x_m};
  PersonTask upper{"upper_shelf", {x, y, c.board_top_z_m[1] + o.half_size_m[2] + 0.02}, c.front_x_m};
  return {lower, upper};
}

std::vector<SimUser> paper_users() {
  // About as variable as the people who taught the guides: the bundled demonstrations are
  // 12 mm from their guide across the path, per direction (pvg train's report); these
  // users' aims, way points and drift together, 9–14 mm (docs/simulation.md, "Users").
  const auto user = [](const char* name, std::uint64_t seed, double k, double b, double duration, double drift,
                       double reaction, double spread, double gain) {
    SimUser u;
    u.name = name;
    u.seed = seed;
    u.params.stiffness_n_per_m = k;
    u.params.damping_ns_per_m = b;
    u.params.duration_s = duration;
    u.params.drift_m = drift;
    u.params.reaction_s = reaction;
    u.params.start_delay_s = reaction + 0.1;
    u.params.path_spread_m = spread;
    u.params.speed_gain = gain;
    u.params.feedforward_mass_kg = 3.0;
    u.params.smooth_plan = true;
    return u;
  };
  return {
      user("user 1", 0x75736572310000ULL, 250, 30, 2.8, 0.007, 0.20, 0.007, 0.25),
      user("user 2", 0x75736572320000ULL, 180, 20, 3.3, 0.010, 0.30, 0.009, 0.30),
      user("user 3", 0x75736572330000ULL, 320, 35, 2.4, 0.006, 0.15, 0.005, 0.20),
      user("user 4", 0x75736572340000ULL, 220, 25, 3.0, 0.008, 0.25, 0.008, 0.25),
  };
}

const char* to_string(Behaviour b) {
  switch (b) {
    case Behaviour::perform: return "perform";
    case Behaviour::change_intention: return "change_intention";
    case Behaviour::push_away: return "push_away";
  }
  return "?";
}

WayPath::WayPath(std::vector<Vec3<double>> points, Tangents tangents) : p_(std::move(points)), tangents_(tangents) {
  if (p_.size() < 2) throw std::invalid_argument("WayPath: needs at least two points");
  knots_.push_back(0);
  for (std::size_t i = 1; i < p_.size(); ++i) knots_.push_back(knots_.back() + (p_[i] - p_[i - 1]).norm());
  const double total = knots_.back() > 0 ? knots_.back() : 1.0;
  for (double& k : knots_) k /= total;
  for (int i = 0; i <= kPathSamples; ++i) samples_.push_back(at(static_cast<double>(i) / kPathSamples));
  samples_distance_ = PolylineDistance(samples_);
}

Vec3<double> WayPath::tangent_at(std::size_t i) const {
  const std::size_t lo = i == 0 ? 0 : i - 1, hi = std::min(i + 1, p_.size() - 1);
  const double du = knots_[hi] - knots_[lo];
  return du > 0 ? Vec3<double>((p_[hi] - p_[lo]) / du) : Vec3<double>::Zero();
}

Vec3<double> WayPath::at(double u) const {
  u = std::clamp(u, 0.0, 1.0);
  std::size_t seg = 0;
  while (seg + 2 < p_.size() && u > knots_[seg + 1]) ++seg;
  const double span = knots_[seg + 1] - knots_[seg];
  const double t = span > 0 ? (u - knots_[seg]) / span : 0.0, t2 = t * t, t3 = t2 * t;
  if (tangents_ == Tangents::per_length) {  // Hermite: h00 p1 + h10 span m1 + h01 p2 + h11 span m2
    return (2 * t3 - 3 * t2 + 1) * p_[seg] + (t3 - 2 * t2 + t) * span * tangent_at(seg) + (-2 * t3 + 3 * t2) * p_[seg + 1] +
           (t3 - t2) * span * tangent_at(seg + 1);
  }
  const Vec3<double> p0 = seg == 0 ? Vec3<double>(2 * p_[0] - p_[1]) : p_[seg - 1];
  const Vec3<double>& p1 = p_[seg];
  const Vec3<double>& p2 = p_[seg + 1];
  const Vec3<double> p3 = seg + 2 < p_.size() ? p_[seg + 2] : Vec3<double>(2 * p2 - p1);
  return 0.5 * ((2 * p1) + (-p0 + p2) * t + (2 * p0 - 5 * p1 + 4 * p2 - p3) * t2 + (-p0 + 3 * p1 - 3 * p2 + p3) * t3);
}

double WayPath::distance(const Vec3<double>& p) const { return samples_distance_.distance(p); }

WayPath::Nearest WayPath::nearest(const Vec3<double>& p) const {
  Nearest n;
  double best = 1e300;
  for (std::size_t i = 0; i + 1 < samples_.size(); ++i) {
    const Vec3<double> a = samples_[i], ab = samples_[i + 1] - a;
    const double len2 = ab.squaredNorm();
    const double s = len2 > 0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
    const double d2 = (a + s * ab - p).squaredNorm();
    if (d2 < best && len2 > 0) {
      best = d2;
      n.u = (static_cast<double>(i) + s) / static_cast<double>(samples_.size() - 1);
      n.tangent = ab / std::sqrt(len2);
    }
  }
  return n;
}

SimulatedPerson::SimulatedPerson(const PersonParams& params, std::vector<PersonTask> tasks, const EpisodeSpec& episode,
                                 const Vec3<double>& start_m, const Mat3<double>& start_rotation, double t0_s)
    : params_(params), tasks_(std::move(tasks)), episode_(episode), t0_(t0_s), start_rot_(start_rotation) {
  const auto in_range = [&](int k) { return k >= 0 && static_cast<std::size_t>(k) < tasks_.size(); };
  if (!in_range(episode.task)) throw std::invalid_argument("episode: task " + std::to_string(episode.task) + " does not exist");
  if (episode.behaviour == Behaviour::change_intention && !in_range(episode.other_task)) {
    throw std::invalid_argument("episode: other task " + std::to_string(episode.other_task) + " does not exist");
  }
  Draw draw(episode.seed);
  delay_ = std::max(0.05, params.start_delay_s + params.start_delay_spread_s * draw.normal());
  duration_ = params.duration_s * std::max(0.6, 1 + params.duration_spread * draw.normal());
  drift_a_ = Vec3<double>(0.0, params.drift_m * draw.normal(), params.drift_m * draw.normal());
  drift_b_ = Vec3<double>(0.0, 0.5 * params.drift_m * draw.normal(), 0.5 * params.drift_m * draw.normal());
  for (int a = 0; a < 3; ++a) {
    for (int k = 0; k < 2; ++k) {
      tremor_amp_[a][k] = params.tremor_n * draw.uniform(0.5, 1.0);
      tremor_hz_[a][k] = draw.uniform(4.0, 9.0);
      tremor_phase_[a][k] = draw.uniform(0.0, 2 * kPi);
    }
  }
  WayStyle style;
  if (params.path_spread_m > 0) {
    Draw own(episode.seed ^ kStyleStream);
    const double sd = params.path_spread_m;
    style.goal_dx = std::clamp(sd * own.normal(), -kMaxGoalOffsetM, kMaxGoalOffsetM);
    style.goal_dy = std::clamp(sd * own.normal(), -kMaxGoalOffsetM, kMaxGoalOffsetM);
    style.carry_dz = 0.5 * sd * std::fabs(own.normal());
    style.bow_y = sd * own.normal();
    style.bow_z = sd * own.normal();
  }
  // Pointing the tool into the cupboard: the tool frame turned about the base y axis.
  reach_rot_ = Mat3<double>(Eigen::AngleAxisd(-params.reach_turn_rad, Eigen::Vector3d::UnitY()) * start_rotation);
  const PersonTask& task = tasks_[static_cast<std::size_t>(episode.task)];
  const auto tangents = params.smooth_plan ? WayPath::Tangents::per_length : WayPath::Tangents::uniform;
  first_ = WayPath(way_points(start_m, task, style), tangents);
  nominal_ = first_;
  if (episode.behaviour == Behaviour::change_intention) {
    const PersonTask& other = tasks_[static_cast<std::size_t>(episode.other_task)];
    switch_s_ = motion_start_s() + episode.switch_fraction * duration_;
    second_duration_ = (1 - episode.switch_fraction) * duration_ + kSecondMoveExtraS;
    second_ = WayPath(way_points(along_tau(episode.switch_fraction - 1e-9, switch_s_), other, style), tangents);
    nominal_ = WayPath(way_points(start_m, other, style), tangents);  // what the person ends up meaning
  }
}

const PersonTask& SimulatedPerson::goal_task() const {
  const int k = episode_.behaviour == Behaviour::change_intention ? episode_.other_task : episode_.task;
  return tasks_[static_cast<std::size_t>(k)];
}

Vec3<double> SimulatedPerson::drift(double u) const {
  return drift_a_ * std::sin(kPi * u) + drift_b_ * std::sin(2 * kPi * u);
}

double SimulatedPerson::progress(double t) const {
  const double planned = (t - motion_start_s()) / duration_;
  if (params_.speed_gain <= 0 || last_t_ < 0 || t < motion_start_s()) return planned;
  return std::max(tau_, 0.0) + rate_ * (t - std::max(last_t_, motion_start_s())) / duration_;
}

Vec3<double> SimulatedPerson::along_tau(double tau, double) const {
  if (episode_.behaviour == Behaviour::change_intention && tau >= episode_.switch_fraction) {
    return second_.at(min_jerk((tau - episode_.switch_fraction) * duration_ / second_duration_));
  }
  const double u = min_jerk(tau);
  Vec3<double> p = first_.at(u) + drift(u);
  if (episode_.behaviour == Behaviour::push_away) {
    p += episode_.push_offset_m * min_jerk((tau - episode_.switch_fraction) / kPushRampFraction);
  }
  return p;
}

Vec3<double> SimulatedPerson::intended(double t_s) const { return along(t_s) + follow_offset_m_; }

void SimulatedPerson::give_way(double dt, const Vec3<double>& x, const Vec3<double>& guide_force_n) {
  felt_guide_n_ += (guide_force_n - felt_guide_n_) * std::min(1.0, dt / std::max(params_.reaction_s, 1e-3));
  const Vec3<double> u = nominal_.nearest(x).tangent;
  const auto across = [&](const Vec3<double>& v) { return Vec3<double>(v - u * u.dot(v)); };
  const double ft = params_.follow_time_s;
  const double rate = ft <= 0 ? 0.0 : 1.0 / (params_.stiffness_n_per_m * ft);  // [m/(N s)]
  follow_offset_m_ = across(follow_offset_m_ + across(felt_guide_n_) * (rate * dt));
}

SimulatedPerson::Wrench SimulatedPerson::wrench(double t, const Vec3<double>& x, const Vec3<double>& xd,
                                                const Mat3<double>& rotation, const Vec3<double>& omega,
                                                const Vec3<double>& guide_force_n) {
  constexpr double h = 1e-3;
  if (episode_.follows_guide && last_t_ >= 0 && t >= motion_start_s()) give_way(t - last_t_, x, guide_force_n);
  // Advance the progress clock to t, then let the rate answer how well the tool follows.
  const double tau = progress(t);
  if (params_.speed_gain > 0 && t >= motion_start_s()) {
    const double dt = last_t_ < 0 ? 0.0 : std::max(0.0, t - std::max(last_t_, motion_start_s()));
    const double e = (along_tau(tau, t) + follow_offset_m_ - x).norm();
    error_lp_m_ += (e - error_lp_m_) * std::min(1.0, dt / std::max(params_.reaction_s, 1e-3));
    const double g = params_.speed_gain;
    rate_ = std::clamp(1 + g * (1 - error_lp_m_ / params_.speed_error_ref_m), 1 - g, 1 + g);
  }
  tau_ = tau;
  last_t_ = t;
  const Vec3<double> target = along_tau(tau, t) + follow_offset_m_;
  Vec3<double> target_v;
  if (params_.speed_gain > 0) {
    const double dtau = (t >= motion_start_s() ? rate_ : 1.0) * h / duration_;
    target_v = (along_tau(tau + dtau, t) - along_tau(tau - dtau, t)) / (2 * h);
  } else {
    target_v = (along(t + h) - along(t - h)) / (2 * h);
  }
  Vec3<double> f = params_.stiffness_n_per_m * (target - x) + params_.damping_ns_per_m * (target_v - xd);
  if (params_.feedforward_mass_kg > 0) {
    const double dtau = (params_.speed_gain > 0 && t >= motion_start_s() ? rate_ : 1.0) * h / duration_;
    const Vec3<double> accel = (along_tau(tau + dtau, t) - 2 * along_tau(tau, t) + along_tau(tau - dtau, t)) / (h * h);
    f += params_.feedforward_mass_kg * accel;
  }

  for (int a = 0; a < 3; ++a) {
    for (int k = 0; k < 2; ++k) f(a) += tremor_amp_[a][k] * std::sin(2 * kPi * tremor_hz_[a][k] * t + tremor_phase_[a][k]);
  }
  Wrench w;
  w.force_n = cap(f, params_.max_force_n);

  const double s = min_jerk(tau);
  const Eigen::Quaterniond q0(start_rot_), q1(reach_rot_);
  const Mat3<double> want = q0.slerp(s, q1).toRotationMatrix();
  const Eigen::AngleAxisd err(Mat3<double>(want * rotation.transpose()));
  const Vec3<double> e = err.angle() * err.axis();
  w.moment_nm = cap(params_.rot_stiffness_nm_per_rad * e - params_.rot_damping_nms_per_rad * omega, params_.max_moment_nm);
  return w;
}

}  // namespace pvg::host
