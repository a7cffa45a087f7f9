// The robot chain for the fixed-point engine. Kinematics (x_r, J_r, ẋ_r) run in Pose
// (Q5.26): the hand position is what the likelihoods compare with 5 mm-wide guides, so it
// needs ~1e−7 m, and Q13.18 alone gives ~1.5e−5 m after seven joints. Gravity torques
// need range (tens of Nm, Σ m·c up to ~25 kg·m), so g(q) runs in the engine's Scalar on
// the same pose rounded into it (error ~1e−4 Nm). Both are the generic chain code of
// pvg/robot/chain.hpp, instantiated at the two formats.
#pragma once

#include "pvg/fixed/formats.hpp"
#include "pvg/guide/numerics.hpp"
#include "pvg/robot/chain.hpp"

namespace pvg::fixed {

template <int MaxDof>
struct Chain {
  ChainModel<Pose, MaxDof> kinematics;  // frames, axes, tool point (masses unused)
  ChainModel<Scalar, MaxDof> dynamics;  // the same chain in Scalar: masses, centres of mass, gravity
  int dof = 0;                          // equal to kinematics.dof and dynamics.dof
};

// ArmState in the engine's scalar (outputs, torque) plus the precise hand state.
template <int MaxDof>
struct Arm : ArmState<Scalar, MaxDof> {
  Vec3<Pose> hand_position_m{Vec3<Pose>::Zero()};    // x_r
  Vec3<Pose> hand_velocity_mps{Vec3<Pose>::Zero()};  // ẋ_r
};

// The angle q reduced to (−π, π] in Pose: Pose holds ±32 rad, Scalar ±8192 rad.
inline Pose reduce_angle(Scalar q) noexcept {
  constexpr std::int64_t kTwoPiQ40 = 6908435304715;  // 2π · 2^40
  constexpr std::int32_t kPiRaw = Scalar::from_double(3.14159265358979323846).raw();  // picks k only
  const std::int32_t raw = q.raw();
  const std::int32_t turns = (raw >= 0 ? raw + kPiRaw : raw - kPiRaw) / (2 * kPiRaw);
  const std::int64_t reduced_q40 =
      (static_cast<std::int64_t>(raw) << (40 - kScalarFracBits)) - turns * kTwoPiQ40;
  return Pose::from_raw(fixed_detail::shift_to_raw(reduced_q40, 40 - kPoseFracBits));
}

template <int MaxDof>
Arm<MaxDof> arm_state(const Chain<MaxDof>& chain, const VecN<Scalar, MaxDof>& q_rad,
                      const VecN<Scalar, MaxDof>& qd_radps) noexcept {
  VecN<Pose, MaxDof> q_pose = VecN<Pose, MaxDof>::Zero();
  for (int i = 0; i < chain.dof; ++i) q_pose(i) = reduce_angle(q_rad(i));
  const ChainPose<Pose, MaxDof> pose = forward_kinematics(chain.kinematics, q_pose);
  const Eigen::Matrix<Pose, 6, MaxDof> jac = geometric_jacobian(chain.kinematics, pose);

  Arm<MaxDof> arm;
  arm.hand_position_m = pose.tool_position;
  for (int r = 0; r < 3; ++r) {
    arm.hand_velocity_mps(r) = dot<kPoseFracBits>(VecN<Pose, MaxDof>(jac.row(r).transpose()), qd_radps, chain.dof);
  }
  arm.jac_lin = cast<kScalarFracBits>(Eigen::Matrix<Pose, 3, MaxDof>(jac.template topRows<3>()));
  arm.tool_position_m = cast<kScalarFracBits>(arm.hand_position_m);
  arm.tool_velocity_mps = cast<kScalarFracBits>(arm.hand_velocity_mps);

  ChainPose<Scalar, MaxDof> pose_s;
  for (int i = 0; i < chain.dof; ++i) {
    const auto idx = static_cast<std::size_t>(i);
    pose_s.joint_position[idx] = cast<kScalarFracBits>(pose.joint_position[idx]);
    pose_s.joint_axis[idx] = cast<kScalarFracBits>(pose.joint_axis[idx]);
    pose_s.link_com[idx] = cast<kScalarFracBits>(pose.link_com[idx]);
  }
  arm.gravity_nm = gravity_torques(chain.dynamics, pose_s);
  return arm;
}

}  // namespace pvg::fixed
