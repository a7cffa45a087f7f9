// The simulated arm: a MuJoCo model and its state, with joint torques in, joint
// positions and velocities out, a force at the wrist (the person's push), and the
// contacts between the arm or the held object and the cupboard.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "pvg/math/linalg.hpp"

struct mjModel_;
struct mjData_;

namespace pvg::host {

struct Contact {
  std::string arm_geom;       // the arm link or held object that touches
  std::string cupboard_geom;  // the board or wall it touches
  double depth_m = 0;         // penetration (positive)
};

class MujocoArm {
 public:
  // Loads MJCF text; returns nullptr and fills `error` with MuJoCo's message.
  static std::unique_ptr<MujocoArm> load(const std::string& mjcf, std::string& error);
  ~MujocoArm();
  MujocoArm(const MujocoArm&) = delete;
  MujocoArm& operator=(const MujocoArm&) = delete;

  int dof() const { return dof_; }
  double timestep_s() const;
  double time_s() const;

  void set_joint_positions(const std::vector<double>& q_rad);  // and zero velocities
  std::vector<double> joint_positions() const;
  std::vector<double> joint_velocities() const;
  void set_joint_torques(const std::vector<double>& tau_nm);   // clamped to none: drives limit
  // A force on the tool point, in the base frame [N]; held until changed.
  void set_wrist_force(const Vec3<double>& force_n);
  // A force at the tool point and a moment about it, base frame [N], [N m]: a hand
  // that pushes and also holds the tool's orientation.
  void set_wrist_wrench(const Vec3<double>& force_n, const Vec3<double>& moment_nm);
  // Clears the applied wrench.
  void clear_wrist_wrench();

  void step();                // one timestep
  void update_kinematics();   // positions of bodies and sites for the current q
  // Positions and velocities of bodies and sites for the current q, q̇ (after step()).
  void update_state();
  void set_joint_state(int joint, double q_rad, double qd_radps);  // no forward pass

  Vec3<double> tool_position() const;
  Mat3<double> tool_rotation() const;          // tool frame axes as columns, base frame
  Vec3<double> tool_velocity() const;          // [m/s], base frame (after update_state())
  Vec3<double> tool_angular_velocity() const;  // [rad/s], base frame (after update_state())
  std::vector<Contact> cupboard_contacts() const;

 private:
  MujocoArm(mjModel_* m, mjData_* d);
  mjModel_* model_;
  mjData_* data_;
  int dof_ = 0;
  int tool_site_ = -1;
  int tool_body_ = -1;
  // Body positions and centres of mass are those of the current q (update_state() ran and
  // nothing moved since): set_wrist_wrench() needs not compute them again.
  bool com_current_ = false;
};

}  // namespace pvg::host
