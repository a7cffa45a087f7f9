// The simulated person of the experiments: a hand on the wrist that pushes the tool
// towards where the person means it to be and holds its orientation, as an impedance
// (spring-damper) towards an intended path followed with a minimum-jerk time profile.
// Human imperfection, all drawn from the episode's seed: the path drifts sideways and
// vertically, the hand trembles, the start and the duration vary. The force and the
// moment are bounded, as a person's are.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "pvg/host/polyline_distance.hpp"
#include "pvg/host/sim_world.hpp"
#include "pvg/math/linalg.hpp"

namespace pvg::host {

// Where a task puts the object: the tool point at release, and the cupboard front the
// object passes at goal height.
struct PersonTask {
  std::string name;
  Vec3<double> goal_m{Vec3<double>::Zero()};
  double entry_x_m = 0.50;
};

// The paper's two tasks in this cupboard: the object 2 cm above the lower or the middle
// board, 12.5 cm into the shelf (with the default cupboard the tool at z = 0.30 and
// 0.62 m: the spots of the synthetic demonstrations of host/train).
std::vector<PersonTask> cupboard_person_tasks(const CupboardSpec& cupboard = {}, const HeldObjectSpec& object = {});

struct PersonParams {
  double stiffness_n_per_m = 250;        // hand impedance towards the intended point
  double damping_ns_per_m = 30;
  double rot_stiffness_nm_per_rad = 8;   // the wrist held at the intended orientation
  double rot_damping_nms_per_rad = 0.8;
  double max_force_n = 40;               // a comfortable push (ISO/TS 15066 hand: 140 N)
  double max_moment_nm = 4;
  double duration_s = 2.8;               // nominal time of the motion
  double duration_spread = 0.15;         // σ of the duration, relative
  double start_delay_s = 0.3;            // before the hand starts moving
  double start_delay_spread_s = 0.1;     // σ
  double drift_m = 0.03;                 // σ of the lateral and vertical drift of the path
  double tremor_n = 1.5;                 // amplitude of the hand's tremor force
  double arrive_tolerance_m = 0.02;      // task done: the tool this close to the goal...
  double arrive_speed_mps = 0.05;        // ...and this slow
  // The tool is turned from pointing down (the ready pose) towards pointing into the
  // cupboard by this angle about the base y axis [rad]: 70° leaves it 20° below level,
  // which keeps the wrist above the held object as it slides in. 0: orientation kept.
  double reach_turn_rad = 1.2217304763960306;
  // The person's own way of doing the task, drawn per episode from its seed (none of it
  // from the demonstrations' synthesiser): σ of the offsets of the goal spot (x, y), of the
  // height the object is carried in at (above the goal) and of the bow of the approach
  // (y, z at its middle) [m]. 0: the task's nominal way points.
  double path_spread_m = 0;
  // Speed that answers the guidance: progress along the plan runs at a rate
  //   clamp(1 + speed_gain · (1 − e/speed_error_ref_m), 1 − speed_gain, 1 + speed_gain)
  // with e the distance of the tool from where the person aims, low-passed with the
  // reaction time: a hand kept on its path (small e) goes faster, one pulled or held off
  // it goes slower. 0: the planned minimum-jerk timing, whatever happens.
  double speed_gain = 0;
  double speed_error_ref_m = 0.02;
  double reaction_s = 0.2;  // time constant of that adaptation (and how late the hand answers) [s]
  // The hand anticipates the arm's inertia: it adds this mass times the planned
  // acceleration, as a person who has learnt the arm does [kg]. 0: a pure impedance.
  double feedforward_mass_kg = 0;
  // The plan's speed is continuous through the way points (tangents scaled to each
  // segment's length, WayPath::Tangents::per_length), as a person's hand moves. false:
  // the first session's Catmull–Rom, whose speed steps at a way point between segments of
  // unequal length (by their ratio: ×2 where the approach meets the 5 cm level run), a
  // step the impedance and the feedforward answer with a kick of up to max_force_n.
  bool smooth_plan = false;
  // A hand that lets a guide lead (EpisodeSpec::follows_guide) moves its aim, across its
  // own path (off the path's tangent at the point nearest the tool), in the direction of
  // the guide force it feels, at the rate F/(k · follow_time_s) [m/s] (k the hand's
  // stiffness): the aim gives way to a steady pull of the guide in about follow_time_s,
  // while the hand still holds the tool at the aim against everything else. The felt
  // force is low-passed with the reaction time.
  double follow_time_s = 0.3;
};

// One of the simulated users of the experiments (docs/simulation.md, "Users"): a name, a
// seed of its own and its PersonParams.
struct SimUser {
  std::string name;
  std::uint64_t seed = 1;
  PersonParams params;
};

// The four users of `pvg experiment paper`, with different stiffness, damping, speed,
// drift, reaction time and way of doing the task.
std::vector<SimUser> paper_users();

enum class Behaviour {
  perform,           // go to task's goal
  change_intention,  // go to task's goal, then at switch_fraction change to other_task's
  push_away,         // go to task's goal, then from switch_fraction push push_offset_m off it
};

struct EpisodeSpec {
  Behaviour behaviour = Behaviour::perform;
  int task = 0;
  int other_task = 1;
  double switch_fraction = 0.5;  // of the motion's duration
  Vec3<double> push_offset_m{0.0, -0.15, 0.0};
  std::uint64_t seed = 1;
  double timeout_s = 8.0;        // after the start of the motion
  double hold_s = 0.3;           // kept still at the goal before the episode ends
  // The person lets the guide lead (a user "using" guide 1, the paper's Fig. 9 A.1): the
  // same path and timing, but the aim gives way across the path to the guide force felt
  // (PersonParams::follow_time_s). false: the hand holds its own path.
  bool follows_guide = false;
};

const char* to_string(Behaviour b);

// A path through way points, parametrised by chord length: a cubic Hermite through them.
class WayPath {
 public:
  enum class Tangents {
    uniform,     // Catmull–Rom's (p[i+1] − p[i−1]) / 2 per segment: the speed steps at a way point
    per_length,  // (p[i+1] − p[i−1]) / (u[i+1] − u[i−1]) per unit of u: continuous speed (C1)
  };
  WayPath() = default;
  explicit WayPath(std::vector<Vec3<double>> points, Tangents tangents = Tangents::uniform);
  Vec3<double> at(double u) const;  // u ∈ [0, 1]
  // Distance from p to the path (densely sampled) [m].
  double distance(const Vec3<double>& p) const;
  // The point of the path nearest to p: its parameter u and the unit tangent there.
  struct Nearest {
    double u = 0;
    Vec3<double> tangent{Vec3<double>::Zero()};
  };
  Nearest nearest(const Vec3<double>& p) const;

 private:
  Vec3<double> tangent_at(std::size_t i) const;  // per unit of u (Tangents::per_length)

  std::vector<Vec3<double>> p_;
  std::vector<double> knots_;
  Tangents tangents_ = Tangents::uniform;
  std::vector<Vec3<double>> samples_;
  PolylineDistance samples_distance_;  // distance() over samples_
};

class SimulatedPerson {
 public:
  struct Wrench {
    Vec3<double> force_n{Vec3<double>::Zero()};
    Vec3<double> moment_nm{Vec3<double>::Zero()};
  };

  // The hand takes the tool where it is (start_m, start_rotation) at time t0_s.
  SimulatedPerson(const PersonParams& params, std::vector<PersonTask> tasks, const EpisodeSpec& episode,
                  const Vec3<double>& start_m, const Mat3<double>& start_rotation, double t0_s);

  // The push at time t for the tool's state now; `guide_force_n` is the force the guides
  // apply at the tool (F_res), what a following hand yields to (EpisodeSpec::follows_guide).
  Wrench wrench(double t_s, const Vec3<double>& x_m, const Vec3<double>& xd_mps, const Mat3<double>& rotation,
                const Vec3<double>& omega_radps, const Vec3<double>& guide_force_n = Vec3<double>::Zero());

  Vec3<double> intended(double t_s) const;   // where the hand aims (imperfections included)
  Vec3<double> follow_offset() const { return follow_offset_m_; }  // how far the aim gave way to the guide
  // The path the person means to follow, without imperfection (for the position error).
  const WayPath& nominal_path() const { return nominal_; }
  const PersonTask& goal_task() const;       // the task in force at the end
  double motion_start_s() const { return t0_ + delay_; }
  double motion_duration_s() const { return duration_; }
  const EpisodeSpec& episode() const { return episode_; }
  const PersonParams& params() const { return params_; }

 private:
  Vec3<double> drift(double u) const;
  Vec3<double> along_tau(double tau, double t_s) const;  // the planned point at progress tau, drift included
  Vec3<double> along(double t_s) const { return along_tau(progress(t_s), t_s); }
  double progress(double t_s) const;  // fraction of the planned duration done by t_s (tau)
  // follows_guide: the aim's shift towards where the guide pulls, advanced by dt.
  void give_way(double dt, const Vec3<double>& x, const Vec3<double>& guide_force_n);

  PersonParams params_;
  std::vector<PersonTask> tasks_;
  EpisodeSpec episode_;
  double t0_;
  double delay_ = 0, duration_ = 1;
  Mat3<double> start_rot_, reach_rot_;
  WayPath first_, second_, nominal_;
  double switch_s_ = 0, second_duration_ = 1;
  Vec3<double> drift_a_{Vec3<double>::Zero()}, drift_b_{Vec3<double>::Zero()};
  // Progress clock: tau at time last_t_ (the latest wrench), advancing at rate_ per
  // planned duration; the low-passed tracking error behind the rate.
  double tau_ = 0, rate_ = 1, last_t_ = -1, error_lp_m_ = 0;
  Vec3<double> felt_guide_n_{Vec3<double>::Zero()}, follow_offset_m_{Vec3<double>::Zero()};
  double tremor_amp_[3][2] = {}, tremor_hz_[3][2] = {}, tremor_phase_[3][2] = {};
};

}  // namespace pvg::host
