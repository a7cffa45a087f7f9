// Synthetic demonstrations of the paper's cupboard task (section VI): from near the arm's
// ready pose to a goal on the lower or the upper shelf of a cupboard in front of the
// robot, as a person would show them by hand: the goal spot, the path, the speed profile,
// pauses, tremor and sensor noise all vary, all drawn from one seed.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "pvg/host/train/demonstration.hpp"

namespace pvg::host::train {

// Where things are, in the base frame of host/data/robots/panda_like.urdf [m]; the
// cupboard is the simulated one (host/sim CupboardSpec: front at x = 0.50 m, boards with
// tops at z = 0.24 and 0.56 m, the held object ±0.04 m about the tool point).
struct CupboardGeometry {
  Eigen::Vector3d ready_tool_m{0.307, 0.0, 0.487};  // tool point at the ready pose
  double front_x_m = 0.50;                         // the cupboard's open front
  double goal_x_min_m = 0.60, goal_x_max_m = 0.65;  // where objects are put down
  double goal_y_min_m = 0.10, goal_y_max_m = 0.15;
  // Tool height when the object is released: it then hangs 2 cm above either board.
  double lower_goal_z_m = 0.30, upper_goal_z_m = 0.62;
};

// One task: put the object somewhere in `goal_min_m`…`goal_max_m` (uniform), having
// reached the goal height before passing x = entry_x_m (the cupboard front).
struct SynthTask {
  std::string name;
  Eigen::Vector3d goal_min_m, goal_max_m;
  double entry_x_m = 0.50;
};

// The two tasks of the paper: "lower_shelf" and "upper_shelf".
std::vector<SynthTask> cupboard_tasks(const CupboardGeometry& geometry = {});

// A demonstration that matches no task: the object is put on the table to the right.
SynthTask stray_task(const CupboardGeometry& geometry = {});

struct SynthOptions {
  static constexpr int kDefaultPerTask = 8;
  static constexpr double kDefaultRateHz = 100.0;
  CupboardGeometry geometry;
  std::vector<SynthTask> tasks = cupboard_tasks();
  int per_task = kDefaultPerTask;
  int outliers = 0;  // extra demonstrations of stray_task, named "outlier_NN"
  std::uint64_t seed = 1;
  double rate_hz = kDefaultRateHz;  // recording rate
};

// Demonstrations named "<task>_NN" (NN from 01), task by task, then the outliers.
// Throws TrainError for options out of range (naming the option).
std::vector<Demonstration> synthesize_demos(const SynthOptions& options);

}  // namespace pvg::host::train
