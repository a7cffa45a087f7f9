// The engine's one customisation point per scalar: how the numerically delicate steps
// of a tick are evaluated. GuideEngine<S, L> owns the algorithm (the order of the steps,
// the per-guide loop, faults, the envelope); GuideNumerics<S, L> supplies the model,
// parameter and chain representations and the step functions it calls.
//
// This primary template is the floating-point one (float, double): it forwards to the
// generic functions, so those scalars behave exactly as the functions themselves do.
// Fixed point brings its own specialisation (pvg/fixed/numerics.hpp), because no single
// Q format holds positions, precisions, forces and log-weights at once.
#pragma once

#include <array>
#include <type_traits>

#include "pvg/gmr/evaluate.hpp"
#include "pvg/guide/blend.hpp"
#include "pvg/guide/params.hpp"
#include "pvg/guide/virtual_mechanism.hpp"
#include "pvg/robot/chain.hpp"
#include "pvg/safety/envelope.hpp"
#include "pvg/status.hpp"

namespace pvg {

// What one tick needs from the robot chain at the current joint state.
template <typename S, int MaxDof>
struct ArmState {
  Eigen::Matrix<S, 3, MaxDof> jac_lin{Eigen::Matrix<S, 3, MaxDof>::Zero()};  // J_r linear rows [m/rad]
  VecN<S, MaxDof> gravity_nm{VecN<S, MaxDof>::Zero()};  // g(q) [Nm]
  Vec3<S> tool_position_m{Vec3<S>::Zero()};             // x_r [m]
  Vec3<S> tool_velocity_mps{Vec3<S>::Zero()};           // ẋ_r [m/s]
};

template <typename S, typename L>
struct GuideNumerics {
  static_assert(std::is_floating_point_v<S>,
                "no GuideNumerics for this scalar; for fixed point include pvg/fixed/engine.hpp");
  static constexpr int kMaxGaussians = L::kMaxGaussians;
  static constexpr int kMaxDof = L::kMaxDof;

  using Source = GmrModel<S, kMaxGaussians>;  // what add_guide takes (the trainer's, the image's form)
  using Model = GmrTable<S, kMaxGaussians>;   // what the engine keeps and the tick reads
  using Params = ControllerParams<S>;
  using Chain = ChainModel<S, kMaxDof>;
  using Arm = ArmState<S, kMaxDof>;
  using Rail = GmrSample<S>;
  using Likelihood = GuideLikelihood<S>;
  using JointVector = VecN<S, kMaxDof>;
  using Phase = S;  // how the engine stores each cart's phase
  using Step = CartStep<S>;

  static Phase to_phase(S s) noexcept { return s; }
  static S from_phase(Phase s) noexcept { return s; }

  static Status validate(const Params& params) noexcept { return validate_params(params); }

  // A float board must not need double arithmetic, even here: the rate is an integer ≤ 10⁴.
  static S tick_period_s(std::uint32_t tick_rate_hz) noexcept {
    return S(1) / static_cast<S>(tick_rate_hz);
  }

  // The source's Gaussians beyond the limit are not read: check_model then refuses the count.
  static void compile(const Source& source, Model& out) noexcept { compile_gmr(source, out); }

  static Status check_model(const Model& model) noexcept {
    if (model.count < 1) return Status::empty_guide;
    if (model.count > kMaxGaussians) return Status::too_many_gaussians;
    for (int e = 0; e < model.count; ++e) {
      const auto& g = model.terms[static_cast<std::size_t>(e)];
      bool finite = math::is_finite(g.log_weight) && math::is_finite(g.mean_s) && math::is_finite(g.inv_var_s) &&
                    all_finite(g.mean_x) && all_finite(g.slope);
      for (const S c : g.cond_cov) finite = finite && math::is_finite(c);
      if (!finite) return Status::non_finite_value;
      if (!(S(0) < g.inv_var_s)) return Status::invalid_parameter;
    }
    return Status::ok;
  }

  static Arm arm_state(const Chain& chain, const JointVector& q_rad, const JointVector& qd_radps) noexcept {
    const ChainPose<S, kMaxDof> pose = forward_kinematics(chain, q_rad);
    const Eigen::Matrix<S, 6, kMaxDof> jac = geometric_jacobian(chain, pose);
    Arm arm;
    arm.jac_lin = jac.template topRows<3>();
    arm.tool_position_m = pose.tool_position;
    arm.tool_velocity_mps = arm.jac_lin * qd_radps;
    arm.gravity_nm = gravity_torques(chain, pose);
    return arm;
  }

  static Rail rail(const Model& model, S phase, const Params& params) noexcept {
    return evaluate_gmr(model, phase, params.cov_floor_m2);
  }

  static CartStep<S> step(const Rail& rail, S phase, const Arm& arm, const Params& params, S dt_s) noexcept {
    return step_cart(rail, phase, arm.tool_position_m, arm.tool_velocity_mps, params.stiffness_n_per_m,
                     params.damping_ns_per_m, params.phase_regularisation_ns,
                     params.max_phase_rate_per_s, dt_s);
  }

  // |x_r − μ_vm(s)|² [m²]: how far the hand is from the rail at s (a hot swap starts a new
  // guide's cart at the phase that minimises it, guide/engine.hpp swap_guides).
  static S rail_distance_sq(const Rail& rail, const Arm& arm) noexcept {
    return Vec3<S>(arm.tool_position_m - rail.mean).squaredNorm();
  }

  // Mahalanobis distance of the hand and √|Σ_vm|; valid = false if Σ_vm is not PD.
  static Likelihood likelihood(const Rail& rail, const Arm& arm) noexcept {
    const Cholesky3<S> chol = Cholesky3<S>::factor(rail.cov, S(0));
    if (!chol.ok) return {};
    const Vec3<S> y = chol.solve_lower(Vec3<S>(arm.tool_position_m - rail.mean));
    return {y.squaredNorm(), chol.sqrt_det(), true};
  }

  template <int MaxGuides>
  static std::array<S, MaxGuides> weights(const std::array<Likelihood, MaxGuides>& lik, int guide_count,
                                          GuideMode mode) noexcept {
    return blend_weights<S, MaxGuides>(lik, guide_count, mode);
  }

  static Vec3<S> cap(const Vec3<S>& force_n, S cap_n, TickFaults& faults) noexcept {
    return cap_force(force_n, cap_n, faults);
  }
};

}  // namespace pvg
