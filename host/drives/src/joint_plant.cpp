#include "pvg/host/joint_plant.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace pvg::host {

JointPlant::JointPlant(const Chain& chain, std::vector<PlantJoint> joints, const Joints& q0_rad)
    : chain_(chain), joints_(std::move(joints)), q_(q0_rad), qd_(Joints::Zero()), torque_nm_(Joints::Zero()),
      brake_(static_cast<std::size_t>(chain.dof), true) {
  if (static_cast<int>(joints_.size()) != chain.dof) {
    throw std::invalid_argument("JointPlant: " + std::to_string(joints_.size()) + " joint parameters for a chain of " +
                                std::to_string(chain.dof) + " joints");
  }
}

std::vector<PlantJoint> JointPlant::joints_from_chain(const Chain& chain, const Joints& q0_rad, double rotor_kgm2) {
  const ChainPose<double, config::kMaxDof> pose = forward_kinematics(chain, q0_rad);
  std::vector<PlantJoint> out(static_cast<std::size_t>(chain.dof));
  for (int i = 0; i < chain.dof; ++i) {
    const auto ii = static_cast<std::size_t>(i);
    double inertia = rotor_kgm2;
    for (int k = i; k < chain.dof; ++k) {
      const auto kk = static_cast<std::size_t>(k);
      const Vec3<double> r = pose.link_com[kk] - pose.joint_position[ii];
      const Vec3<double> perp = r - pose.joint_axis[ii] * pose.joint_axis[ii].dot(r);
      inertia += chain.joints[kk].link_mass_kg * perp.squaredNorm();
    }
    out[ii].inertia_kgm2 = std::max(inertia, 0.01);
  }
  return out;
}

JointPlant::Joints JointPlant::gravity() const {
  return gravity_torques(chain_, forward_kinematics(chain_, q_));
}

Vec3<double> JointPlant::tool_position() const { return forward_kinematics(chain_, q_).tool_position; }

void JointPlant::step(double dt_s) {
  const ChainPose<double, config::kMaxDof> pose = forward_kinematics(chain_, q_);
  const Joints hold = gravity_torques(chain_, pose);
  Joints external = Joints::Zero();
  if (tool_force_n_.squaredNorm() > 0) {
    const auto jac = geometric_jacobian(chain_, pose);
    external = jac.topRows<3>().transpose() * tool_force_n_;
  }
  for (int i = 0; i < chain_.dof; ++i) {
    const auto ii = static_cast<std::size_t>(i);
    if (brake_[ii]) {
      qd_(i) = 0;
      continue;
    }
    const PlantJoint& p = joints_[ii];
    const double net = torque_nm_(i) + external(i) - hold(i) - p.viscous_nms * qd_(i);
    double v = qd_(i) + dt_s * net / p.inertia_kgm2;
    const double friction_dv = dt_s * p.coulomb_nm / p.inertia_kgm2;
    v = std::abs(v) <= friction_dv ? 0.0 : v - std::copysign(friction_dv, v);
    qd_(i) = v;
    q_(i) += dt_s * v;
  }
}

}  // namespace pvg::host
