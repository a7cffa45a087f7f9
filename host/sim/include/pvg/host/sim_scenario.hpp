// Named scenarios of `pvg sim`: which episodes the simulated person performs. They are
// the building blocks of the paper's experiments (section VI).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "pvg/host/person.hpp"

namespace pvg::host {

struct ScenarioOptions {
  std::string name = "task";   // task | switch | escape | sequence
  int task = 0;                // the task performed (switch: the first intention)
  int episodes = 1;
  std::uint64_t seed = 1;      // episode k has seed + k
  double switch_fraction = 0.5;
  double push_m = 0.15;        // escape: how far the person pushes off the path (−y)
  double timeout_s = 8.0;
};

// The episodes of a scenario, or throws std::invalid_argument naming the bad option.
//   task      perform `task` `episodes` times
//   switch    start towards `task`, change to the other at switch_fraction
//   escape    perform `task`, from switch_fraction push push_m sideways off it
//   sequence  alternate the two tasks, starting with `task`
std::vector<EpisodeSpec> scenario_episodes(const ScenarioOptions& options, int task_count);

}  // namespace pvg::host
