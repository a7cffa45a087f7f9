#include "pvg/host/sim_scenario.hpp"

#include <stdexcept>

namespace pvg::host {

std::vector<EpisodeSpec> scenario_episodes(const ScenarioOptions& o, int task_count) {
  if (o.task < 0 || o.task >= task_count) {
    throw std::invalid_argument("--task " + std::to_string(o.task) + ": 0.." + std::to_string(task_count - 1));
  }
  if (o.episodes < 1 || o.episodes > 10000) throw std::invalid_argument("--episodes " + std::to_string(o.episodes) + ": 1..10000");
  if (!(o.switch_fraction > 0 && o.switch_fraction < 1)) throw std::invalid_argument("--switch: between 0 and 1");
  if (!(o.timeout_s > 0 && o.timeout_s <= 120)) throw std::invalid_argument("--timeout: 0..120 s");
  std::vector<EpisodeSpec> out;
  for (int k = 0; k < o.episodes; ++k) {
    EpisodeSpec e;
    e.seed = o.seed + static_cast<std::uint64_t>(k);
    e.task = o.task;
    e.other_task = (o.task + 1) % task_count;
    e.switch_fraction = o.switch_fraction;
    e.timeout_s = o.timeout_s;
    if (o.name == "task") {
      e.behaviour = Behaviour::perform;
    } else if (o.name == "switch") {
      e.behaviour = Behaviour::change_intention;
    } else if (o.name == "escape") {
      e.behaviour = Behaviour::push_away;
      e.push_offset_m = Vec3<double>(0.0, -o.push_m, 0.0);
    } else if (o.name == "sequence") {
      e.behaviour = Behaviour::perform;
      e.task = (o.task + k) % task_count;
    } else {
      throw std::invalid_argument("--scenario '" + o.name + "': one of task, switch, escape, sequence");
    }
    out.push_back(e);
  }
  return out;
}

}  // namespace pvg::host
