// What both ways of running the simulation load first (sim_session, socketcan_session):
// the robot as the host tools read its URDF — the drives' ratings, the app's limits —
// and the MuJoCo arm built from the same URDF in front of the cupboard, at the ready pose.
#pragma once

#include <memory>
#include <vector>

#include "pvg/host/mujoco_arm.hpp"
#include "pvg/host/sim_session.hpp"
#include "pvg/host/urdf_chain.hpp"

namespace pvg::host {

struct SimArm {
  UrdfChain robot;
  std::unique_ptr<MujocoArm> arm;
};

// Throws std::runtime_error naming the URDF element or MuJoCo's complaint.
SimArm load_sim_arm(const SimConfig& config);

// The Panda-like arm's ready pose as the arm's joint vector: where every episode starts.
std::vector<double> ready_pose(const MujocoArm& arm);

}  // namespace pvg::host
