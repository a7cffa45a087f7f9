// A simple joint-space arm for the simulated drives to move: per joint a constant
// inertia, viscous and Coulomb friction and a holding brake; gravity from the core's
// own chain, so τ = g(q) holds it still; an optional force on the tool point, as a
// hand would push. Joints are coupled only through g(q) and the tool Jacobian; the
// MuJoCo arm of the simulation work replaces this with full rigid-body dynamics.
#pragma once

#include <vector>

#include "pvg/host/drive_plant.hpp"
#include "pvg/limits.hpp"
#include "pvg/robot/chain.hpp"

namespace pvg::host {

struct PlantJoint {
  double inertia_kgm2 = 0.5;     // link + reflected rotor inertia about the axis [kg m²]
  double viscous_nms = 0.5;      // [N m s/rad]
  double coulomb_nm = 0.3;       // friction that holds the joint below this torque [N m]
};

class JointPlant final : public DrivePlant {
 public:
  using Chain = ChainModel<double, config::kMaxDof>;
  using Joints = VecN<double, config::kMaxDof>;

  // One PlantJoint per chain joint.
  JointPlant(const Chain& chain, std::vector<PlantJoint> joints, const Joints& q0_rad);

  // Inertias from the chain's link masses at q0: Σ m_k d_k² over the links beyond the
  // joint (d_k: distance of the link's centre of mass from the joint axis), plus a
  // rotor term, floored at 0.01 kg m².
  static std::vector<PlantJoint> joints_from_chain(const Chain& chain, const Joints& q0_rad, double rotor_kgm2 = 0.05);

  int dof() const override { return chain_.dof; }
  void set_torque(int joint, double torque_nm) override { torque_nm_(joint) = torque_nm; }
  void set_brake(int joint, bool engaged) override { brake_[static_cast<std::size_t>(joint)] = engaged; }
  bool brake(int joint) const override { return brake_[static_cast<std::size_t>(joint)]; }
  double position_rad(int joint) const override { return q_(joint); }
  double velocity_radps(int joint) const override { return qd_(joint); }
  void set_tool_force(const Vec3<double>& force_n) { tool_force_n_ = force_n; }

  // Semi-implicit Euler with friction applied as an impulse that cannot reverse motion.
  void step(double dt_s) override;

  const Joints& q() const { return q_; }
  const Joints& qd() const { return qd_; }
  const Joints& torque() const { return torque_nm_; }
  Joints gravity() const;
  Vec3<double> tool_position() const;
  const Chain& chain() const { return chain_; }

 private:
  Chain chain_;
  std::vector<PlantJoint> joints_;
  Joints q_, qd_, torque_nm_;
  std::vector<bool> brake_;
  Vec3<double> tool_force_n_{Vec3<double>::Zero()};
};

}  // namespace pvg::host
