#include "pvg/host/sim_arm.hpp"

#include <stdexcept>
#include <string>

#include "pvg/host/scripted_hand.hpp"
#include "pvg/host/sim_world.hpp"

namespace pvg::host {

SimArm load_sim_arm(const SimConfig& config) {
  SimArm out;
  UrdfError uerr;
  if (!load_urdf_chain(config.urdf_path, config.world.root_link, config.world.tool_link, out.robot, uerr)) {
    throw std::runtime_error(uerr.message);
  }
  WorldSpec world = config.world;
  world.urdf_path = config.urdf_path;
  std::string err;
  const std::string mjcf = build_world_mjcf(world, err);
  if (mjcf.empty()) throw std::runtime_error(err);
  out.arm = MujocoArm::load(mjcf, err);
  if (!out.arm) throw std::runtime_error(err);
  out.arm->set_joint_positions(ready_pose(*out.arm));
  return out;
}

std::vector<double> ready_pose(const MujocoArm& arm) {
  const VecN<double, config::kMaxDof> ready = panda_ready_pose();
  return std::vector<double>(ready.data(), ready.data() + arm.dof());
}

}  // namespace pvg::host
