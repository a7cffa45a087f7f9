#include "pvg/host/episode_monitor.hpp"

#include <algorithm>
#include <cmath>

#include "pvg/host/csv_number.hpp"

namespace pvg::host {
namespace {

constexpr double kPlacingRadiusM = 0.03;  // the object on the goal's board this close to the goal: placing

// The board a task's object is put on: the highest board top below the goal.
std::string goal_board(const CupboardSpec& c, const PersonTask& task) {
  int best = 0;
  for (int b = 0; b < 3; ++b) {
    if (c.board_top_z_m[b] < task.goal_m.z()) best = b;
  }
  return std::string(kCupboardPrefix) + "board" + std::to_string(best);
}

}  // namespace

EpisodeMonitor::EpisodeMonitor(const SimConfig& config, const EpisodeSpec& episode, const MujocoArm& arm,
                               const MujocoPlant& plant, const SimulatedPerson& person, GuidePaths guide_paths,
                               double t0_s, const EpisodeLogs& logs)
    : config_(&config),
      episode_(&episode),
      arm_(&arm),
      plant_(&plant),
      person_(&person),
      guide_paths_(guide_paths.begin(), guide_paths.end()),
      t0_s_(t0_s),
      logs_(logs),
      goal_board_(goal_board(config.world.cupboard, person.goal_task())) {
  const std::size_t guides = guide_paths_.size();
  res_.seed = episode.seed;
  res_.behaviour = to_string(episode.behaviour);
  res_.task = person.goal_task().name;
  res_.max_weight.assign(guides, 0.0);
  res_.dominant_from.assign(guides, -1.0);
  if (logs_.csv && logs_.csv->empty()) write_csv_header();
}

void EpisodeMonitor::write_csv_header() {
  const int guides = static_cast<int>(guide_paths_.size());
  std::string& h = *logs_.csv;
  h = "episode,t_s";
  for (int j = 0; j < arm_->dof(); ++j) h += ",q" + std::to_string(j);
  h += ",x,y,z,xi,yi,zi";
  for (int n = 0; n < guides; ++n) h += ",s" + std::to_string(n);
  for (int n = 0; n < guides; ++n) h += ",w" + std::to_string(n);
  h += ",fx,fy,fz,hx,hy,hz";
  for (int j = 0; j < arm_->dof(); ++j) h += ",tau" + std::to_string(j);
  h += ",contacts,collision,error_m\n";
}

bool EpisodeMonitor::observe(double t, const GuideSample& g, const SimulatedPerson::Wrench& hand) {
  const PersonTask& goal = person_->goal_task();
  const double motion_start = person_->motion_start_s();
  const Vec3<double> x = arm_->tool_position();
  const Vec3<double> xd = arm_->tool_velocity();
  ++res_.cycles;
  // Contacts: a collision unless it is the object being put on the goal's board.
  const std::vector<Contact> contacts = arm_->cupboard_contacts();
  bool collision = false;
  for (const Contact& c : contacts) {
    const bool placing =
        c.arm_geom == kObjectGeom && c.cupboard_geom == goal_board_ && (x - goal.goal_m).norm() < kPlacingRadiusM;
    if (placing) continue;
    collision = true;
    if (res_.first_contact.empty()) res_.first_contact = c.arm_geom + "/" + c.cupboard_geom;
  }
  if (collision) {
    res_.collided = true;
    ++res_.collision_cycles;
  }
  const bool moving = t >= motion_start && arrived_at_s_ < 0;
  const double error = person_->nominal_path().distance(x);
  if (moving) {
    error_sum_m_ += error;
    ++error_count_;
    res_.max_error_m = std::max(res_.max_error_m, error);
    // Against the taught mean: the guide of the goal's task (guides follow the task order).
    const EpisodeSpec& e = person_->episode();
    const auto taught = static_cast<std::size_t>(e.behaviour == Behaviour::change_intention ? e.other_task : e.task);
    if (taught < guide_paths_.size()) taught_sum_m_ += guide_paths_[taught].distance(x);
  }
  double gdist = guide_paths_.empty() ? 0.0 : 1e300;
  for (const PolylineDistance& p : guide_paths_) gdist = std::min(gdist, p.distance(x));
  if (t >= motion_start) res_.max_guide_distance_m = std::max(res_.max_guide_distance_m, gdist);
  res_.final_guide_distance_m = gdist;
  res_.max_guide_force_n = std::max(res_.max_guide_force_n, g.force_norm_n);
  force_sum_n_ += g.force_norm_n;
  res_.max_hand_force_n = std::max(res_.max_hand_force_n, hand.force_n.norm());
  for (std::size_t n = 0; n < guide_paths_.size(); ++n) {
    res_.max_weight[n] = std::max(res_.max_weight[n], g.weight[n]);
    double& from = res_.dominant_from[n];
    if (from < 0 && t >= motion_start && g.weight[n] > 0.9) from = (t - motion_start) / person_->motion_duration_s();
  }
  if (arrived_at_s_ < 0 && t >= motion_start && (x - goal.goal_m).norm() < config_->person.arrive_tolerance_m &&
      xd.norm() < config_->person.arrive_speed_mps) {
    arrived_at_s_ = t;
  }
  if (logs_.csv) write_csv_row(t, x, g, hand, contacts.size(), collision, error);
  return (arrived_at_s_ >= 0 && t >= arrived_at_s_ + episode_->hold_s) || t >= motion_start + episode_->timeout_s;
}

void EpisodeMonitor::write_csv_row(double t, const Vec3<double>& x, const GuideSample& g,
                                   const SimulatedPerson::Wrench& hand, std::size_t contacts, bool collision,
                                   double error) {
  const int guides = static_cast<int>(guide_paths_.size());
  std::string& r = *logs_.csv;
  r += std::to_string(logs_.episode_index);
  append_csv_number(r, t - t0_s_);
  for (int j = 0; j < arm_->dof(); ++j) append_csv_number(r, plant_->position_rad(j));
  for (int a = 0; a < 3; ++a) append_csv_number(r, x(a));
  const Vec3<double> xi = person_->intended(t);
  for (int a = 0; a < 3; ++a) append_csv_number(r, xi(a));
  for (int n = 0; n < guides; ++n) append_csv_number(r, g.phase[static_cast<std::size_t>(n)]);
  for (int n = 0; n < guides; ++n) append_csv_number(r, g.weight[static_cast<std::size_t>(n)]);
  for (int a = 0; a < 3; ++a) append_csv_number(r, g.force_n(a));
  for (int a = 0; a < 3; ++a) append_csv_number(r, hand.force_n(a));
  for (int j = 0; j < arm_->dof(); ++j) append_csv_number(r, plant_->torques_nm()[static_cast<std::size_t>(j)]);
  r += "," + std::to_string(contacts) + (collision ? ",1" : ",0");
  append_csv_number(r, error);
  r += '\n';
}

EpisodeResult EpisodeMonitor::finish(const GuideSample& last) const {
  EpisodeResult res = res_;
  const double motion_start = person_->motion_start_s();
  for (std::size_t n = 0; n < guide_paths_.size(); ++n) {
    res.final_phase.push_back(last.phase[n]);
    res.final_weight.push_back(last.weight[n]);
  }
  res.completed = arrived_at_s_ >= 0;
  res.final_goal_distance_m = (arm_->tool_position() - person_->goal_task().goal_m).norm();
  res.motion_start_s = motion_start - t0_s_;
  res.arrival_s = res.completed ? arrived_at_s_ - t0_s_ : -1.0;
  res.execution_time_s = res.completed ? arrived_at_s_ - motion_start : episode_->timeout_s;
  res.mean_error_m = error_count_ > 0 ? error_sum_m_ / error_count_ : 0.0;
  res.mean_taught_error_m = error_count_ > 0 ? taught_sum_m_ / error_count_ : 0.0;
  res.mean_guide_force_n = res.cycles > 0 ? force_sum_n_ / res.cycles : 0.0;
  return res;
}

}  // namespace pvg::host
