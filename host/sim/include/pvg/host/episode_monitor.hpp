// What one episode is measured by, cycle by cycle: the tool's distance from the path
// the person meant, arrival at the goal, contacts with the cupboard (placing the object
// on the goal's board excepted), distance from the nearest guide mean, the guides'
// force and weights; and the CSV row of each cycle. The lockstep session feeds it the
// app's own output every control cycle; the multi-process session (`pvg sim --can`)
// feeds it every plant step with the app's telemetry as last received.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "pvg/limits.hpp"
#include "pvg/gmr/evaluate.hpp"
#include "pvg/host/mujoco_arm.hpp"
#include "pvg/host/mujoco_plant.hpp"
#include "pvg/host/person.hpp"
#include "pvg/host/polyline_distance.hpp"
#include "pvg/host/sim_session.hpp"
#include "pvg/image/model.hpp"

namespace pvg::host {

// The guides' output as the monitor sees it.
struct GuideSample {
  Vec3<double> force_n{Vec3<double>::Zero()};  // F_res [N]
  double force_norm_n = 0;                     // |F_res| [N], as the source computed it
  std::array<double, config::kMaxGuides> phase{}, weight{};
};

// Each guide's mean path, sampled along its phase: what "distance to a guide" means.
using GuidePaths = std::vector<std::vector<Vec3<double>>>;
template <class L>
GuidePaths guide_mean_paths(const image::ImageModel<L>& model, int samples = 200) {
  GuidePaths paths(static_cast<std::size_t>(model.guide_count));
  for (int n = 0; n < model.guide_count; ++n) {
    for (int i = 0; i <= samples; ++i) {
      const float s = static_cast<float>(i) / static_cast<float>(samples);
      const auto g = evaluate_gmr(model.guides[static_cast<std::size_t>(n)].gmr, s, 0.0f);
      paths[static_cast<std::size_t>(n)].push_back(g.mean.template cast<double>());
    }
  }
  return paths;
}

class EpisodeMonitor {
 public:
  // t0_s: when the person took the tool (the CSV's time zero). The arm, plant and
  // person must outlive the monitor.
  EpisodeMonitor(const SimConfig& config, const EpisodeSpec& episode, const MujocoArm& arm, const MujocoPlant& plant,
                 const SimulatedPerson& person, GuidePaths guide_paths, double t0_s, const EpisodeLogs& logs);

  // One observation at time t_s; true once the episode is over (held at the goal for
  // the episode's hold time, or timed out).
  bool observe(double t_s, const GuideSample& guides, const SimulatedPerson::Wrench& hand);

  // The result so far, completed by the end state (final phases and weights).
  EpisodeResult finish(const GuideSample& last) const;

 private:
  void write_csv_header();
  void write_csv_row(double t_s, const Vec3<double>& x, const GuideSample& g, const SimulatedPerson::Wrench& hand,
                     std::size_t contacts, bool collision, double error_m);

  const SimConfig* config_;
  const EpisodeSpec* episode_;
  const MujocoArm* arm_;
  const MujocoPlant* plant_;
  const SimulatedPerson* person_;
  std::vector<PolylineDistance> guide_paths_;
  double t0_s_;
  EpisodeLogs logs_;
  std::string goal_board_;
  EpisodeResult res_;
  double arrived_at_s_ = -1;
  double error_sum_m_ = 0, taught_sum_m_ = 0, force_sum_n_ = 0;
  int error_count_ = 0;
};

}  // namespace pvg::host
