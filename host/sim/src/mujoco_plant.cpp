#include "pvg/host/mujoco_plant.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace pvg::host {

MujocoPlant::MujocoPlant(MujocoArm& arm)
    : arm_(&arm),
      tau_(static_cast<std::size_t>(arm.dof()), 0.0),
      brake_(static_cast<std::size_t>(arm.dof()), 1) {
  read_state();
  hold_q_ = q_;
  arm_->set_joint_torques(tau_);
  arm_->update_state();
}

void MujocoPlant::reset_pose(const std::vector<double>& q_rad) {
  arm_->set_joint_positions(q_rad);
  std::fill(tau_.begin(), tau_.end(), 0.0);
  std::fill(brake_.begin(), brake_.end(), 1);
  arm_->set_joint_torques(tau_);
  arm_->update_state();
  read_state();
  hold_q_ = q_;
}

void MujocoPlant::read_state() {
  q_ = arm_->joint_positions();
  qd_ = arm_->joint_velocities();
}

void MujocoPlant::set_torque(int joint, double torque_nm) { tau_[idx(joint)] = torque_nm; }

void MujocoPlant::set_brake(int joint, bool engaged) {
  char& b = brake_[idx(joint)];
  if (engaged && !b) hold_q_[idx(joint)] = q_[idx(joint)];  // closes where the joint is
  b = engaged ? 1 : 0;
}

void MujocoPlant::step(double dt_s) {
  const double ts = arm_->timestep_s();
  const double n = std::round(dt_s / ts);
  if (n < 1 || std::fabs(n * ts - dt_s) > 1e-9) {
    throw std::invalid_argument("MujocoPlant: step " + std::to_string(dt_s) + " s is not a whole number of the model's " +
                                std::to_string(ts) + " s timesteps");
  }
  for (int k = 0; k < static_cast<int>(n); ++k) {
    arm_->set_joint_torques(tau_);
    arm_->step();
    for (int j = 0; j < dof(); ++j) {
      if (brake_[idx(j)]) {
        arm_->set_joint_state(j, hold_q_[idx(j)], 0.0);
      }
    }
    ++steps_;
  }
  arm_->update_state();
  read_state();
}

}  // namespace pvg::host
