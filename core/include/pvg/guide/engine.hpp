// The guide engine: one tick of the multiple-probabilistic-virtual-guide controller.
//
//   q, q̇ ─► chain: x_r, J_r, ẋ_r, g(q)
//        ─► each guide n: GMR at s_n (eq. 18–20) ─► cart step (eq. 6) ─► F_n (eq. 7)
//        ─► weights by mode (eq. 13–15) ─► F_res = Σ w_n F_n
//        ─► envelope: finite check, |F| cap ─► τ = g(q) + J_rᵀ F_res ─► torque-step limit
//
// Storage is fixed by the Limits type; the tick does not allocate, throw or block, and
// its work depends only on the loaded guide, Gaussian and joint counts. How each step is
// evaluated in the scalar S (and the model, parameter and chain types) comes from
// GuideNumerics<S, L> (pvg/guide/numerics.hpp): one algorithm for every scalar.
#pragma once

#include <array>
#include <type_traits>
#include <utility>

#include "pvg/gmr/evaluate.hpp"
#include "pvg/guide/blend.hpp"
#include "pvg/guide/numerics.hpp"
#include "pvg/guide/params.hpp"
#include "pvg/guide/virtual_mechanism.hpp"
#include "pvg/check.hpp"
#include "pvg/limits.hpp"
#include "pvg/robot/chain.hpp"
#include "pvg/safety/envelope.hpp"

namespace pvg {

template <typename S, typename L = DefaultLimits>
class GuideEngine {
 public:
  static constexpr int kMaxGuides = L::kMaxGuides;
  static constexpr int kMaxGaussians = L::kMaxGaussians;
  static constexpr int kMaxDof = L::kMaxDof;
  using Scalar = S;
  using Numerics = GuideNumerics<S, L>;
  using Source = typename Numerics::Source;  // a guide as add_guide takes it
  using Model = typename Numerics::Model;    // a guide as the engine keeps it (a hot swap's loads fill one)
  using Chain = typename Numerics::Chain;
  using Params = typename Numerics::Params;
  using JointVector = VecN<S, kMaxDof>;

  struct Output {
    JointVector torque_nm{JointVector::Zero()};  // command after the envelope [Nm]
    JointVector gravity_nm{JointVector::Zero()};  // g(q) [Nm]
    Vec3<S> force_n{Vec3<S>::Zero()};            // F_res after the cap [N]
    Vec3<S> tool_position_m{Vec3<S>::Zero()};    // x_r [m]
    Vec3<S> tool_velocity_mps{Vec3<S>::Zero()};  // ẋ_r [m/s]
    std::array<S, kMaxGuides> phase{};           // s_n after this tick
    std::array<S, kMaxGuides> weight{};          // w_n by mode
    std::array<Vec3<S>, kMaxGuides> guide_force_n{};  // F_vm^n before weighting [N]
    TickFaults faults{};
  };

  // Sets the robot and the controller parameters; clears nothing else.
  Status configure(const Params& params, const Chain& chain) noexcept {
    if (const Status s = Numerics::validate(params); s != Status::ok) return s;
    if (chain.dof < 1) return Status::no_joints;
    if (chain.dof > kMaxDof) return Status::too_many_joints;
    params_ = params;
    chain_ = chain;
    dt_s_ = Numerics::tick_period_s(params.tick_rate_hz);
    mode_ = params.default_mode;
    configured_ = true;
    reset();
    return Status::ok;
  }

  void clear_guides() noexcept { guide_count_ = 0; }

  // Compiled into the engine's storage in place, then checked; a refused guide is not added.
  Status add_guide(const Source& source) noexcept {
    if (guide_count_ >= kMaxGuides) return Status::too_many_guides;
    if (source.count > kMaxGaussians) return Status::too_many_gaussians;
    Model& model = guides_[static_cast<std::size_t>(guide_count_)];
    Numerics::compile(source, model);
    if (const Status s = Numerics::check_model(model); s != Status::ok) return s;
    phase_[static_cast<std::size_t>(guide_count_)] = Phase{};
    ++guide_count_;
    return Status::ok;
  }

  using Phase = typename Numerics::Phase;  // the carts' state s_n (S, or finer)
  using Arm = typename Numerics::Arm;
  using Distance = decltype(Numerics::rail_distance_sq(std::declval<const typename Numerics::Rail&>(),
                                                       std::declval<const Arm&>()));

  // The search for the phase whose rail point is nearest the hand (a new guide's cart at a
  // hot swap), coarse to fine: the 17 phases k/16, then the 1/64 steps within ±3/64 of the
  // best — 23 rail evaluations instead of 65 for the same 1/64 resolution, the rail's
  // nearest point being unique near the hand. As a job of bounded steps (search_phase) so
  // that a swap of many new guides can spread its searches over idle polls (the app's
  // GuideSwap, guide_swap.hpp); nearest_phase runs it to the end.
  static constexpr int kPhaseSearchEvaluations = 23;
  struct PhaseSearch {
    S best = S(0);
    S at = S(0);  // the coarse pass's last phase
    S below = S(0), above = S(0);  // the fine pass's last phases on either side
    Distance best_distance{};
    int evaluated = 0;  // of kPhaseSearchEvaluations
    bool done() const noexcept { return evaluated == kPhaseSearchEvaluations; }
    Phase phase() const noexcept { return Numerics::to_phase(best); }
  };

  // The hand for a search: the arm at q_rad (the chain's forward kinematics).
  Arm hand_at(const JointVector& q_rad) const noexcept { return Numerics::arm_state(chain_, q_rad, JointVector::Zero()); }

  // At most `evaluations` (≥ 1) more of the search's rail evaluations of `model` against
  // `arm`; true once `search` is done (its phase()).
  bool search_phase(PhaseSearch& search, const Model& model, const Arm& arm, int evaluations) const noexcept {
    constexpr S kCoarse = math::cst<S>(1.0 / 16);
    constexpr S kFine = math::cst<S>(1.0 / 64);
    const auto distance = [&](S phase) noexcept {
      return Numerics::rail_distance_sq(Numerics::rail(model, Numerics::to_phase(phase), params_), arm);
    };
    const auto consider = [&](S phase) noexcept {
      const auto d = distance(phase);
      if (d < search.best_distance) {
        search.best_distance = d;
        search.best = phase;
      }
    };
    for (int n = 0; n < (evaluations < 1 ? 1 : evaluations) && !search.done(); ++n) {
      const int i = search.evaluated++;
      if (i == 0) {
        search.best = S(0);
        search.at = S(0);
        search.best_distance = distance(S(0));
      } else if (i <= 16) {
        consider(search.at = search.at + kCoarse);
        if (i == 16) search.below = search.above = search.best;  // the fine pass's centre
      } else if ((i - 17) % 2 == 0) {
        search.below = search.below - kFine;
        search.above = search.above + kFine;
        if (S(0) <= search.below) consider(search.below);
      } else if (search.above <= S(1)) {
        consider(search.above);
      }
    }
    return search.done();
  }

  // A hot swap between two ticks (the app's guide_swap.hpp): the guide set becomes `count`
  // guides, guide n written in place by `load(n, Model&)` (a Status; no copy of the set is
  // held anywhere). Guide n's cart keeps the phase old guide phase_from[n] had (−1: a new
  // guide, its cart starts at the phase, to 1/64, whose rail point is nearest the hand at
  // q_rad: the PhaseSearch run to the end, 23 rail evaluations per new guide). The torque
  // command is not touched: the next tick's torque-step limit starts from the last one, so
  // the torque stays continuous.
  // A load or model refusal returns its Status and leaves the engine without guides (the
  // caller stops the arm and loads a whole model again).
  template <typename LoadGuide>
  Status swap_guides(int count, LoadGuide&& load, const std::array<int, kMaxGuides>& phase_from,
                     const JointVector& q_rad) noexcept {
    const Arm arm = hand_at(q_rad);
    return install_guides(count, load, phase_from, nullptr, &arm);
  }

  // The same swap with the new guides' phases searched before (PhaseSearch, over idle
  // polls): guide n with phase_from[n] = −1 starts at new_phase[n]. Nothing is searched
  // here, so the install costs the loads only.
  template <typename LoadGuide>
  Status install_guides(int count, LoadGuide&& load, const std::array<int, kMaxGuides>& phase_from,
                        const std::array<Phase, kMaxGuides>& new_phase) noexcept {
    return install_guides(count, load, phase_from, &new_phase, nullptr);
  }

  // Takes effect at the next tick. The torque-step limit keeps the change smooth.
  void set_mode(GuideMode mode) noexcept { mode_ = mode; }
  GuideMode mode() const noexcept { return mode_; }

  Status set_phase(int guide, S phase) noexcept {
    if (guide < 0 || guide >= guide_count_) return Status::bad_guide_index;
    if (!math::is_finite(phase)) return Status::non_finite_value;
    phase_[static_cast<std::size_t>(guide)] = Numerics::to_phase(math::clamp(phase, S(0), S(1)));
    return Status::ok;
  }

  // Carts back to the start of their rails; the torque command restarts from zero.
  void reset() noexcept {
    phase_.fill(Phase{});
    previous_torque_nm_ = JointVector::Zero();
    out_ = Output{};
  }

  // The torque the joints hold now, e.g. gravity compensation preloaded into the drives
  // as their brakes release; the next tick's torque-step limit starts from it.
  void seed_torque(const JointVector& torque_nm) noexcept { previous_torque_nm_ = torque_nm; }

  int guide_count() const noexcept { return guide_count_; }
  bool configured() const noexcept { return configured_; }
  const Params& params() const noexcept { return params_; }
  const Chain& chain() const noexcept { return chain_; }
  const Model& guide(int n) const noexcept {
    PVG_DCHECK(n >= 0 && n < guide_count_);
    return guides_[static_cast<std::size_t>(n)];
  }
  const Output& last_output() const noexcept { return out_; }
  S tick_period_s() const noexcept { return dt_s_; }

  // One tick (the file comment). Defined below the class and compiled once per scalar
  // the library ships (core/src/instances; extern template at the end of this file).
  // Declared inline as it was in the class: the boards compile it into the app's poll.
  const Output& tick(const JointVector& q_rad, const JointVector& qd_radps) noexcept;

 private:
  Phase nearest_phase(const Model& model, const Arm& arm) const noexcept {
    PhaseSearch search;
    while (!search_phase(search, model, arm, kPhaseSearchEvaluations)) {
    }
    return search.phase();
  }

  template <typename LoadGuide>
  Status install_guides(int count, LoadGuide& load, const std::array<int, kMaxGuides>& phase_from,
                        const std::array<Phase, kMaxGuides>* new_phase, const Arm* arm) noexcept {
    if (count < 1) return Status::empty_guide;  // (the app refuses such an image before)
    if (count > kMaxGuides) return Status::too_many_guides;
    const std::array<Phase, kMaxGuides> old = phase_;
    const int old_count = guide_count_;
    guide_count_ = 0;
    for (int n = 0; n < count; ++n) {
      const auto i = static_cast<std::size_t>(n);
      if (const Status s = load(n, guides_[i]); s != Status::ok) return s;
      if (const Status s = Numerics::check_model(guides_[i]); s != Status::ok) return s;
      const int from = phase_from[i];
      if (from >= 0 && from < old_count) {
        phase_[i] = old[static_cast<std::size_t>(from)];
      } else {
        phase_[i] = new_phase != nullptr ? (*new_phase)[i] : nearest_phase(guides_[i], *arm);
      }
    }
    for (int n = count; n < kMaxGuides; ++n) {
      const auto i = static_cast<std::size_t>(n);
      phase_[i] = Phase{};
      out_.phase[i] = S(0);
      out_.weight[i] = S(0);
      out_.guide_force_n[i] = Vec3<S>::Zero();
    }
    guide_count_ = count;
    return Status::ok;
  }

  std::array<Model, kMaxGuides> guides_{};
  std::array<Phase, kMaxGuides> phase_{};
  int guide_count_ = 0;
  Params params_{};
  Chain chain_{};
  S dt_s_{math::cst<S>(1e-3)};
  GuideMode mode_{GuideMode::hard};
  bool configured_ = false;
  JointVector previous_torque_nm_{JointVector::Zero()};
  Output out_{};
};

template <typename S, typename L>
inline auto GuideEngine<S, L>::tick(const JointVector& q_rad, const JointVector& qd_radps) noexcept -> const Output& {
  const int dof = chain_.dof;
  TickFaults faults;
  if (!all_finite(q_rad, dof) || !all_finite(qd_radps, dof)) {
    // Nothing trustworthy to compute with: no guide force, hold the last torque.
    faults.set(TickFault::non_finite_input);
    out_.force_n = Vec3<S>::Zero();
    out_.weight.fill(S(0));
    out_.torque_nm = previous_torque_nm_;
    out_.faults = faults;
    return out_;
  }

  const typename Numerics::Arm arm = Numerics::arm_state(chain_, q_rad, qd_radps);
  out_.gravity_nm = arm.gravity_nm;
  out_.tool_position_m = arm.tool_position_m;
  out_.tool_velocity_mps = arm.tool_velocity_mps;

  std::array<typename Numerics::Likelihood, kMaxGuides> likelihood{};
  for (int n = 0; n < guide_count_; ++n) {
    const auto i = static_cast<std::size_t>(n);
    const typename Numerics::Rail rail = Numerics::rail(guides_[i], phase_[i], params_);
    const typename Numerics::Step step = Numerics::step(rail, phase_[i], arm, params_, dt_s_);
    // Each cart moves on its own, whatever its weight.
    if (math::is_finite(step.next_phase)) phase_[i] = step.next_phase;
    out_.guide_force_n[i] = step.force_n;

    likelihood[i] = Numerics::likelihood(rail, arm);
    if (!likelihood[i].valid) faults.set(TickFault::covariance_not_pd);
    out_.phase[i] = Numerics::from_phase(phase_[i]);
  }

  out_.weight = Numerics::template weights<kMaxGuides>(likelihood, guide_count_, mode_);
  Vec3<S> force = Vec3<S>::Zero();
  for (int n = 0; n < guide_count_; ++n) {
    const auto i = static_cast<std::size_t>(n);
    if (out_.weight[i] == S(0)) continue;  // soft/zero: a far guide adds nothing, even a NaN
    force += out_.weight[i] * out_.guide_force_n[i];
  }
  if (!all_finite(force)) {
    faults.set(TickFault::non_finite_force);
    force = Vec3<S>::Zero();
  }
  force = Numerics::cap(force, params_.force_cap_n, faults);

  JointVector wanted = out_.gravity_nm + arm.jac_lin.transpose() * force;
  if (!all_finite(wanted, dof)) {
    faults.set(TickFault::non_finite_torque);
    wanted = previous_torque_nm_;
    force = Vec3<S>::Zero();
  }
  out_.force_n = force;
  out_.torque_nm =
      limit_torque_step(wanted, previous_torque_nm_, dof, params_.torque_step_cap_nm, faults);
  previous_torque_nm_ = out_.torque_nm;
  out_.faults = faults;
  return out_;
}

// Compiled once, in core/src/instances (PVG_CORE_SCALARS), not in every file that ticks.
// The boards compile the tick into its caller instead (PVG_TICK_INLINE, core/CMakeLists.txt).
#if !PVG_TICK_INLINE
extern template class GuideEngine<float, DefaultLimits>;
extern template class GuideEngine<double, DefaultLimits>;
#endif

}  // namespace pvg
