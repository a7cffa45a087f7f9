// The joints' envelope, applied by the app to the engine's torques before they become
// drive commands (the guides never see it), from each joint's limits (the image's, URDF
// <limit>; robot/joint_limits.hpp):
//   position  within `band_rad` of a limit: a repulsive torque k·(band − d) towards the
//             inside (d: distance to the limit), k = repulsive_share · effort / band, so
//             it reaches repulsive_share of the effort at the limit and stays there past it;
//             past the limit the guide's torque on that joint is dropped where it pushes
//             further out (gravity compensation stays)
//   velocity  above the limit: damping c·(|q̇| − v) against the motion,
//             c = damping_share · effort / (0.2 v), so it reaches damping_share of the
//             effort at 1.2 v; above overspeed_factor · v the app latches a fault
//   torque    |τ| ≤ effort: the drive command's limit (torque_output.hpp), set at boot
// Everything in the scalar S with +, −, × and comparisons only, so the fixed-point app
// runs it unchanged; the gains are computed once at boot.
#pragma once

#include <type_traits>

#include "pvg/math/scalar.hpp"
#include "pvg/robot/joint_limits.hpp"

namespace pvg {

struct JointEnvelopeConfig {
  float band_rad = 0.1f;          // width of the repulsive band before each position limit [rad]
  float repulsive_share = 0.5f;   // repulsive torque at the limit, as a share of the effort
  float damping_share = 0.5f;     // damping torque at 1.2× the velocity limit, share of the effort
  float overspeed_factor = 1.2f;  // |q̇| above this × the velocity limit latches a fault
};

// One joint's envelope in the app's scalar.
template <typename S>
struct JointEnvelope {
  S lower_rad{0}, upper_rad{0};
  S band_rad{0};
  S repulsive_nm_per_rad{0};  // k
  S max_repulsive_nm{0};      // k · band
  S velocity_radps{0};
  S damping_nm_s_per_rad{0};  // c
  S overspeed_radps{0};
  bool active = false;        // false: no limits known, nothing applied

  static S to_s(float v) noexcept {
    if constexpr (std::is_same_v<S, float>) {
      return v;
    } else if constexpr (requires { S::from_float(v); }) {
      return S::from_float(v);  // fixed point: integer arithmetic, no soft double
    } else {
      return math::cst<S>(static_cast<double>(v));
    }
  }

  // At boot. The gains are worked out in binary32 (the limits' own precision, and no
  // soft double on the M4F), then converted to S once.
  static JointEnvelope from(const JointLimit& l, const JointEnvelopeConfig& c) noexcept {
    JointEnvelope e;
    const float v = l.velocity_radps;
    e.lower_rad = to_s(l.lower_rad);
    e.upper_rad = to_s(l.upper_rad);
    e.band_rad = to_s(c.band_rad);
    e.repulsive_nm_per_rad = to_s(c.repulsive_share * l.effort_nm / c.band_rad);
    e.max_repulsive_nm = to_s(c.repulsive_share * l.effort_nm);
    e.velocity_radps = to_s(v);
    e.damping_nm_s_per_rad = to_s(c.damping_share * l.effort_nm / (0.2f * v));
    e.overspeed_radps = to_s(c.overspeed_factor * v);
    e.active = is_valid(l);
    return e;
  }
};

// What the envelope did to one joint this tick.
struct JointEnvelopeEffect {
  bool repelled = false;   // inside a band or past a limit
  bool guide_cut = false;  // past a limit: the guide's outward torque dropped
  bool damped = false;     // above the velocity limit
  bool overspeed = false;  // above overspeed_factor × the velocity limit
};

// The torque for one joint: gravity + guide (the engine's split of its command), then the
// envelope's repulsion and damping added [N m].
template <typename S>
S apply_joint_envelope(const JointEnvelope<S>& e, S q_rad, S qd_radps, S gravity_nm, S guide_nm,
                       JointEnvelopeEffect& effect) noexcept {
  if (!e.active) return gravity_nm + guide_nm;
  const S zero(0);
  S repulsive = zero;
  const S to_lower = q_rad - e.lower_rad, to_upper = e.upper_rad - q_rad;
  if (to_lower < e.band_rad) {
    repulsive = to_lower < zero ? e.max_repulsive_nm : e.repulsive_nm_per_rad * (e.band_rad - to_lower);
    if (to_lower < zero && guide_nm < zero) {
      guide_nm = zero;
      effect.guide_cut = true;
    }
    effect.repelled = true;
  }
  if (to_upper < e.band_rad) {
    repulsive = repulsive - (to_upper < zero ? e.max_repulsive_nm : e.repulsive_nm_per_rad * (e.band_rad - to_upper));
    if (to_upper < zero && zero < guide_nm) {
      guide_nm = zero;
      effect.guide_cut = true;
    }
    effect.repelled = true;
  }
  S damping = zero;
  if (e.velocity_radps < qd_radps) {
    damping = zero - e.damping_nm_s_per_rad * (qd_radps - e.velocity_radps);
    effect.damped = true;
  } else if (qd_radps < zero - e.velocity_radps) {
    damping = e.damping_nm_s_per_rad * (zero - e.velocity_radps - qd_radps);
    effect.damped = true;
  }
  effect.overspeed = e.overspeed_radps < qd_radps || qd_radps < zero - e.overspeed_radps;
  return gravity_nm + guide_nm + repulsive + damping;
}

}  // namespace pvg
