// A serial chain of revolute joints, described the way URDF does: each joint has a
// fixed origin transform from its parent link and a rotation axis in its own frame;
// each moving link has a mass and a centre of mass. Links fixed to the last joint
// (flange, hand, held tool) are merged into the last link by the host loader.
#pragma once

#include <array>

#include "pvg/math/angle.hpp"
#include "pvg/math/linalg.hpp"

namespace pvg {

template <typename S>
struct JointSpec {
  Mat3<S> origin_rotation{Mat3<S>::Identity()};  // parent link → joint frame at q = 0
  Vec3<S> origin_position{Vec3<S>::Zero()};      // [m], in the parent link frame
  Vec3<S> axis{Vec3<S>::UnitZ()};                // unit axis in the joint frame
  S link_mass_kg{};                              // mass of the link this joint moves
  Vec3<S> link_com_m{Vec3<S>::Zero()};           // its centre of mass in the joint frame
};

template <typename S, int MaxDof>
struct ChainModel {
  std::array<JointSpec<S>, MaxDof> joints{};
  int dof = 0;
  Vec3<S> tool_point_m{Vec3<S>::Zero()};  // the guided point, in the last joint's frame
  Mat3<S> tool_rotation{Mat3<S>::Identity()};  // tool frame orientation in the last joint's frame
  Vec3<S> gravity_mps2{S(0), S(0), math::cst<S>(-9.80665)};  // in the base frame
};

// World-frame quantities of one configuration, from which the Jacobian and the gravity
// torques follow without recomputing the forward kinematics.
template <typename S, int MaxDof>
struct ChainPose {
  std::array<Vec3<S>, MaxDof> joint_position{};  // [m]
  std::array<Vec3<S>, MaxDof> joint_axis{};      // unit
  std::array<Vec3<S>, MaxDof> link_com{};        // [m]
  Mat3<S> tool_rotation{Mat3<S>::Identity()};  // tool frame in the base frame
  Vec3<S> tool_position{Vec3<S>::Zero()};  // x_r [m]
};

// R = I + sinθ [k]× + (1 − cosθ) [k]×² for a unit axis k (Rodrigues). θ beyond ±π is
// reduced first (math/angle.hpp), so no input makes sin/cos slow.
template <typename S>
Mat3<S> axis_rotation(const Vec3<S>& k, S angle_rad) noexcept {
  const S theta = math::reduce_angle(angle_rad);
  S s, c;
  math::sincos(theta, s, c);
  Mat3<S> kx;
  kx << S(0), -k.z(), k.y(), k.z(), S(0), -k.x(), -k.y(), k.x(), S(0);
  return Mat3<S>::Identity() + s * kx + (S(1) - c) * (kx * kx);
}

template <typename S, int MaxDof>
ChainPose<S, MaxDof> forward_kinematics(const ChainModel<S, MaxDof>& chain,
                                        const VecN<S, MaxDof>& q_rad) noexcept {
  ChainPose<S, MaxDof> pose;
  Mat3<S> r = Mat3<S>::Identity();
  Vec3<S> p = Vec3<S>::Zero();
  for (int i = 0; i < chain.dof; ++i) {
    const auto idx = static_cast<std::size_t>(i);
    const JointSpec<S>& j = chain.joints[idx];
    p += r * j.origin_position;
    r = r * j.origin_rotation;
    pose.joint_position[idx] = p;
    pose.joint_axis[idx] = r * j.axis;
    r = r * axis_rotation(j.axis, q_rad(i));
    pose.link_com[idx] = p + r * j.link_com_m;
  }
  pose.tool_rotation = r * chain.tool_rotation;
  pose.tool_position = p + r * chain.tool_point_m;
  return pose;
}

// Geometric Jacobian of the tool point: rows 0–2 linear [m/rad], rows 3–5 angular.
template <typename S, int MaxDof>
Eigen::Matrix<S, 6, MaxDof> geometric_jacobian(const ChainModel<S, MaxDof>& chain,
                                               const ChainPose<S, MaxDof>& pose) noexcept {
  Eigen::Matrix<S, 6, MaxDof> jac = Eigen::Matrix<S, 6, MaxDof>::Zero();
  for (int i = 0; i < chain.dof; ++i) {
    const auto idx = static_cast<std::size_t>(i);
    const Vec3<S>& z = pose.joint_axis[idx];
    jac.template block<3, 1>(0, i) = cross(z, Vec3<S>(pose.tool_position - pose.joint_position[idx]));
    jac.template block<3, 1>(3, i) = z;
  }
  return jac;
}

// g(q): the joint torques [Nm] that hold the chain still against gravity.
// One backward pass: the links beyond joint i act like one mass at their joint
// centre of mass, so τ_i = −z_iᵀ ((Σ m_j c_j − (Σ m_j) p_i) × g).
template <typename S, int MaxDof>
VecN<S, MaxDof> gravity_torques(const ChainModel<S, MaxDof>& chain,
                                const ChainPose<S, MaxDof>& pose) noexcept {
  VecN<S, MaxDof> tau = VecN<S, MaxDof>::Zero();
  S mass_beyond = S(0);
  Vec3<S> moment_beyond = Vec3<S>::Zero();  // Σ m_j c_j [kg m]
  for (int i = chain.dof - 1; i >= 0; --i) {
    const auto idx = static_cast<std::size_t>(i);
    const S m = chain.joints[idx].link_mass_kg;
    mass_beyond += m;
    moment_beyond += m * pose.link_com[idx];
    const Vec3<S> lever = moment_beyond - mass_beyond * pose.joint_position[idx];
    tau(i) = -pose.joint_axis[idx].dot(cross(lever, chain.gravity_mps2));
  }
  return tau;
}

}  // namespace pvg

namespace pvg {

// The same chain in another scalar (once, at load).
template <typename To, typename From, int MaxDof>
ChainModel<To, MaxDof> convert_chain(const ChainModel<From, MaxDof>& in) noexcept {
  const auto c = [](From v) { return math::cst<To>(math::to_double(v)); };
  const auto v3 = [&](const Vec3<From>& v) { return Vec3<To>(c(v.x()), c(v.y()), c(v.z())); };
  ChainModel<To, MaxDof> out;
  out.dof = in.dof;
  out.tool_point_m = v3(in.tool_point_m);
  for (int r = 0; r < 3; ++r) {
    for (int k = 0; k < 3; ++k) out.tool_rotation(r, k) = c(in.tool_rotation(r, k));
  }
  out.gravity_mps2 = v3(in.gravity_mps2);
  for (int i = 0; i < in.dof; ++i) {
    const auto idx = static_cast<std::size_t>(i);
    const auto& a = in.joints[idx];
    auto& b = out.joints[idx];
    for (int r = 0; r < 3; ++r) {
      for (int k = 0; k < 3; ++k) b.origin_rotation(r, k) = c(a.origin_rotation(r, k));
    }
    b.origin_position = v3(a.origin_position);
    b.axis = v3(a.axis);
    b.link_mass_kg = c(a.link_mass_kg);
    b.link_com_m = v3(a.link_com_m);
  }
  return out;
}

}  // namespace pvg
