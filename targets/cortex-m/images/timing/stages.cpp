#include "stages.hpp"

#include "pvg/cortexm/console.hpp"
#include "stage_tally.hpp"

namespace pvg::image_test {

void print_stages(const fwdata::Scenario& sc, Engine& engine, const TickCounter& counter) noexcept {
  using S = Engine::Scalar;
  using N = Engine::Numerics;
  constexpr int G = Engine::kMaxGuides;
  Stage arm_stage{"arm_state: forward kinematics, Jacobian, x_r, gravity"}, rail_stage{"rail (GMR), all guides"},
      step_stage{"cart step, all guides"}, lik_stage{"likelihood (Cholesky, d^2, log det), all guides"},
      weights_stage{"weights (blend)"}, resultant_stage{"sum w F, cap, g + J^T F, torque step"},
      whole{"whole tick"};
  const Engine::Params& p = engine.params();
  const int states = kBreakdownStates < sc.step_count ? kBreakdownStates : sc.step_count;
  for (int k = 0; k < states; ++k) {
    const fwdata::Input& in = sc.inputs[k];
    prepare_step(engine, in, k == 0);
    const Engine::JointVector q = joint_positions(in);
    const Engine::JointVector qd = joint_velocities(in);
    std::array<typename N::Phase, G> phase{};
    for (int n = 0; n < engine.guide_count() && n < G; ++n) {
      phase[static_cast<std::size_t>(n)] = N::to_phase(math::cst<S>(static_cast<double>(in.phase[n])));
    }
    keep(q);
    keep(qd);
    keep(phase);
    std::uint32_t m = counter.begin();
    const typename N::Arm arm = N::arm_state(engine.chain(), q, qd);
    arm_stage.total += counter.instructions_since(m);
    keep(arm);
    std::array<typename N::Rail, G> rails{};
    std::array<typename N::Step, G> steps{};
    std::array<typename N::Likelihood, G> lik{};
    const int guides = engine.guide_count() < G ? engine.guide_count() : G;  // (≤ G: tells GCC the arrays' bound)
    m = counter.begin();
    for (int n = 0; n < guides; ++n) {
      const auto i = static_cast<std::size_t>(n);
      rails[i] = N::rail(engine.guide(n), phase[i], p);
    }
    rail_stage.total += counter.instructions_since(m);
    keep(rails);
    m = counter.begin();
    for (int n = 0; n < guides; ++n) {
      const auto i = static_cast<std::size_t>(n);
      steps[i] = N::step(rails[i], phase[i], arm, p, engine.tick_period_s());
    }
    step_stage.total += counter.instructions_since(m);
    keep(steps);
    m = counter.begin();
    for (int n = 0; n < guides; ++n) {
      const auto i = static_cast<std::size_t>(n);
      lik[i] = N::likelihood(rails[i], arm);
    }
    lik_stage.total += counter.instructions_since(m);
    keep(lik);
    m = counter.begin();
    const std::array<S, G> w = N::template weights<G>(lik, guides, static_cast<GuideMode>(in.mode));
    weights_stage.total += counter.instructions_since(m);
    keep(w);
    m = counter.begin();
    Vec3<S> force = weighted_force(w, steps, guides);
    TickFaults faults;
    force = N::cap(force, p.force_cap_n, faults);
    const Engine::JointVector wanted = arm.gravity_nm + arm.jac_lin.transpose() * force;
    const Engine::JointVector tau =
        limit_torque_step(wanted, arm.gravity_nm, Engine::kMaxDof, p.torque_step_cap_nm, faults);
    resultant_stage.total += counter.instructions_since(m);
    keep(tau);
    m = counter.begin();
    const Engine::Output& out = engine.tick(q, qd);
    whole.total += counter.instructions_since(m);
    keep(out);
  }
  auto& c = cortexm::console();
  c.text("stages ").text(sc.name).text(" (").text(kEngineName).text(", mean of ").dec(states)
      .text(" states, instructions per tick)").endl();
  print_stage_table({&arm_stage, &rail_stage, &step_stage, &lik_stage, &weights_stage, &resultant_stage}, whole, states);
}

}  // namespace pvg::image_test
