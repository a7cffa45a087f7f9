// The robot chain for the fixed-point engine. Kinematics (x_r, J_r, ẋ_r) run in Pose
// (Q5.26): the hand position is what the likelihoods compare with 5 mm-wide guides, so it
// needs ~1e−7 m, and Q13.18 alone gives ~1.5e−5 m after seven joints. Gravity torques
// need range (tens of Nm, Σ m·c up to ~25 kg·m), so g(q) sums its moments in 64 bits
// from the Pose positions and the Scalar masses and comes out in the engine's Scalar.
// arm_state() is the equations of pvg/robot/chain.hpp written for integers (each sum of
// products exact, rounded once), not the generic code instantiated at Fixed.
#pragma once

#include <array>
#include <cstdint>

#include "pvg/fixed/formats.hpp"
#include "pvg/math/fixed_functions.hpp"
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

// The chain's kinematics and gravity in integer arithmetic: the same equations as
// pvg/robot/chain.hpp (forward_kinematics, geometric_jacobian, gravity_torques), with
// every 3-term product sum accumulated exactly in 64 bits and rounded once, instead of
// a rounded, saturated Fixed multiply and add per term. The ranges that make the exact
// sums fit are to_fixed_chain()'s bounds (load.hpp): rotations have entries ≤ 1,
// offsets ≤ 4 m, the reach ≤ 8 m, Σ m·reach·|g| ≤ 4096 Nm.
namespace chain_detail {
constexpr int kP = kPoseFracBits;

inline Pose pose_from_q52(std::int64_t v) noexcept { return Pose::from_wide(round_half_up(v, kP)); }

// A·B with |A| entries ≤ 1 (a rotation), B in Pose.
inline Mat3<Pose> rot_mul(const Mat3<Pose>& a, const Mat3<Pose>& b) noexcept {
  Mat3<Pose> out;
  for (int c = 0; c < 3; ++c) {
    for (int r = 0; r < 3; ++r) {
      std::int64_t acc = 0;
      for (int m = 0; m < 3; ++m) mac_wide(acc, a(r, m).raw(), b(m, c).raw());
      out(r, c) = pose_from_q52(acc);
    }
  }
  return out;
}

// A·v with |A| entries ≤ 1 (a rotation), v in Pose.
inline Vec3<Pose> rot_vec(const Mat3<Pose>& a, const Vec3<Pose>& v) noexcept {
  Vec3<Pose> out;
  for (int r = 0; r < 3; ++r) {
    std::int64_t acc = 0;
    for (int m = 0; m < 3; ++m) mac_wide(acc, a(r, m).raw(), v(m).raw());
    out(r) = pose_from_q52(acc);
  }
  return out;
}

inline Vec3<Pose> add(const Vec3<Pose>& a, const Vec3<Pose>& b) noexcept {
  return Vec3<Pose>(a(0) + b(0), a(1) + b(1), a(2) + b(2));
}

// R = c·I + s·[k]× + (1 − c)·k kᵀ (Rodrigues) for a unit axis k, with s and c in Q.30:
// each entry is one Q.56 sum rounded once into Pose ((1 − c)·kk as kk·2^30 − c·kk, so
// every product is 32 × 32 bits).
inline Mat3<Pose> axis_rotation(const Vec3<Pose>& k, const fixed_fn::SinCos& sc) noexcept {
  std::int32_t kk[3][3];  // k_i k_j, Q.26 (|k| ≤ 1)
  for (int i = 0; i < 3; ++i) {
    for (int j = i; j < 3; ++j) {
      kk[i][j] = static_cast<std::int32_t>(round_half_up(mul_wide(k(i).raw(), k(j).raw()), kP));
      kk[j][i] = kk[i][j];
    }
  }
  std::int64_t sk[3];  // s·k_i, Q.56
  for (int i = 0; i < 3; ++i) sk[i] = mul_wide(sc.sin_q30, k(i).raw());
  const std::int64_t c_q56 = static_cast<std::int64_t>(sc.cos_q30) << kP;
  const auto entry = [&](int i, int j, std::int64_t extra) {
    const std::int64_t omc_kk = (static_cast<std::int64_t>(kk[i][j]) << 30) - mul_wide(sc.cos_q30, kk[i][j]);
    return Pose::from_wide(round_half_up(omc_kk + extra, 30));  // Q.56 → Q.26
  };
  Mat3<Pose> out;
  out(0, 0) = entry(0, 0, c_q56);
  out(1, 1) = entry(1, 1, c_q56);
  out(2, 2) = entry(2, 2, c_q56);
  // The skew part: s·[k]× = [[0, −s kz, s ky], [s kz, 0, −s kx], [−s ky, s kx, 0]].
  out(0, 1) = entry(0, 1, -sk[2]);
  out(0, 2) = entry(0, 2, sk[1]);
  out(1, 0) = entry(1, 0, sk[2]);
  out(1, 2) = entry(1, 2, -sk[0]);
  out(2, 0) = entry(2, 0, -sk[1]);
  out(2, 1) = entry(2, 1, sk[0]);
  return out;
}

// a × b in Pose (|a| ≤ 1: an axis).
inline Vec3<Pose> axis_cross(const Vec3<Pose>& a, const Vec3<Pose>& b) noexcept {
  const auto m = [](Pose x, Pose y) { return mul_wide(x.raw(), y.raw()); };
  return Vec3<Pose>(pose_from_q52(m(a(1), b(2)) - m(a(2), b(1))), pose_from_q52(m(a(2), b(0)) - m(a(0), b(2))),
                    pose_from_q52(m(a(0), b(1)) - m(a(1), b(0))));
}
}  // namespace chain_detail

template <int MaxDof>
Arm<MaxDof> arm_state(const Chain<MaxDof>& chain, const VecN<Scalar, MaxDof>& q_rad,
                      const VecN<Scalar, MaxDof>& qd_radps) noexcept {
  using namespace chain_detail;
  const ChainModel<Pose, MaxDof>& kin = chain.kinematics;
  const int dof = chain.dof;
  // Forward kinematics (as pvg::forward_kinematics): one sin/cos pair per joint, from the
  // angle as a fraction of a turn (exact modulo a turn for any q).
  std::array<Vec3<Pose>, MaxDof> joint_position;  // written for i < dof
  std::array<Vec3<Pose>, MaxDof> joint_axis;
  std::array<Vec3<Pose>, MaxDof> link_com;
  Mat3<Pose> r = Mat3<Pose>::Identity();
  Vec3<Pose> p = Vec3<Pose>::Zero();
  for (int i = 0; i < dof; ++i) {
    const auto idx = static_cast<std::size_t>(i);
    const JointSpec<Pose>& j = kin.joints[idx];
    p = add(p, rot_vec(r, j.origin_position));
    r = rot_mul(r, j.origin_rotation);
    joint_position[idx] = p;
    joint_axis[idx] = rot_vec(r, j.axis);
    const fixed_fn::SinCos sc = fixed_fn::sincos_q30(fixed_fn::radians_to_turn(q_rad(i).raw(), kScalarFracBits));
    r = rot_mul(r, axis_rotation(j.axis, sc));
    link_com[idx] = add(p, rot_vec(r, j.link_com_m));
  }
  Arm<MaxDof> arm;
  arm.hand_position_m = add(p, rot_vec(r, kin.tool_point_m));

  // Jacobian columns z_i × (x_r − p_i) [m/rad] and ẋ_r = J q̇ (each row one dot()).
  Eigen::Matrix<Pose, 3, MaxDof> jac = Eigen::Matrix<Pose, 3, MaxDof>::Zero();
  for (int i = 0; i < dof; ++i) {
    const auto idx = static_cast<std::size_t>(i);
    const Vec3<Pose> lever(arm.hand_position_m(0) - joint_position[idx](0),
                           arm.hand_position_m(1) - joint_position[idx](1),
                           arm.hand_position_m(2) - joint_position[idx](2));
    jac.col(i) = axis_cross(joint_axis[idx], lever);
  }
  for (int a = 0; a < 3; ++a) {
    arm.hand_velocity_mps(a) = dot<kPoseFracBits>(VecN<Pose, MaxDof>(jac.row(a).transpose()), qd_radps, dof);
  }
  arm.jac_lin = cast<kScalarFracBits>(jac);
  arm.tool_position_m = cast<kScalarFracBits>(arm.hand_position_m);
  arm.tool_velocity_mps = cast<kScalarFracBits>(arm.hand_velocity_mps);

  // g(q) (as pvg::gravity_torques): τ_i = −z_iᵀ (lever_i × g), lever_i = Σ_{j≥i} m_j c_j −
  // (Σ_{j≥i} m_j) p_i, with the moments summed exactly in Q.44 (m in Q.18, c in Q.26) and
  // the lever rounded once into Scalar [kg m].
  const ChainModel<Scalar, MaxDof>& dyn = chain.dynamics;
  Scalar mass_beyond{};                         // [kg]
  std::array<std::int64_t, 3> moment_beyond{};  // Q.44 [kg m]
  const Vec3<Scalar>& g = dyn.gravity_mps2;
  for (int i = dof - 1; i >= 0; --i) {
    const auto idx = static_cast<std::size_t>(i);
    const std::int32_t m = dyn.joints[idx].link_mass_kg.raw();
    mass_beyond += dyn.joints[idx].link_mass_kg;
    std::int32_t lever[3];  // Q.18 [kg m]
    for (int a = 0; a < 3; ++a) {
      const auto ai = static_cast<std::size_t>(a);
      mac_wide(moment_beyond[ai], m, link_com[idx](a).raw());
      lever[a] = fixed_detail::saturate(round_half_up(
          moment_beyond[ai] - mul_wide(mass_beyond.raw(), joint_position[idx](a).raw()), kPoseFracBits));
    }
    // w = lever × g [N m] (Q.18 · Q.18 → Q.18), then τ = −z · w (Q.26 · Q.18 → Q.18).
    std::int64_t tau = 0;  // Q.44
    for (int a = 0; a < 3; ++a) {
      const int b = (a + 1) % 3, c = (a + 2) % 3;
      const std::int32_t w = fixed_detail::saturate(
          round_half_up(mul_wide(lever[b], g(c).raw()) - mul_wide(lever[c], g(b).raw()), kScalarFracBits));
      mac_wide(tau, joint_axis[idx](a).raw(), w);
    }
    arm.gravity_nm(i) = Scalar::from_wide(-round_half_up(tau, kPoseFracBits));
  }
  return arm;
}

}  // namespace pvg::fixed
