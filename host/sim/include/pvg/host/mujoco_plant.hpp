// The MuJoCo arm as the mechanics the simulated CiA 402 drives move (a DrivePlant):
// each drive's torque goes to its joint's motor; a drive that is not enabled holds its
// joint with the holding brake (the joint is pinned where the brake closed). After each
// step the arm's kinematics and velocities are current, for the person and the log.
#pragma once

#include <cstdint>
#include <vector>

#include "pvg/host/drive_plant.hpp"
#include "pvg/host/mujoco_arm.hpp"

namespace pvg::host {

class MujocoPlant final : public DrivePlant {
 public:
  // All brakes engaged at the arm's current pose; `arm` must outlive the plant.
  explicit MujocoPlant(MujocoArm& arm);

  int dof() const override { return arm_->dof(); }
  void set_torque(int joint, double torque_nm) override;
  void set_brake(int joint, bool engaged) override;
  bool brake(int joint) const override { return brake_[idx(joint)] != 0; }
  double position_rad(int joint) const override { return q_[idx(joint)]; }
  double velocity_radps(int joint) const override { return qd_[idx(joint)]; }
  // dt_s must be a whole number of the model's timesteps (throws std::invalid_argument).
  void step(double dt_s) override;

  // Puts the arm at q_rad at rest, every brake closed there (between episodes, with the
  // drives disabled); the torques are cleared.
  void reset_pose(const std::vector<double>& q_rad);

  MujocoArm& arm() { return *arm_; }
  const std::vector<double>& torques_nm() const { return tau_; }
  std::uint64_t steps() const { return steps_; }

 private:
  static std::size_t idx(int j) { return static_cast<std::size_t>(j); }
  void read_state();

  MujocoArm* arm_;
  std::vector<double> tau_, q_, qd_, hold_q_;
  std::vector<char> brake_;
  std::uint64_t steps_ = 0;
};

}  // namespace pvg::host
