#include "breakdown.hpp"

#include <cmath>

#include "pvg/cortexm/console.hpp"
#include "pvg/math/float_functions.hpp"
#include "stage_tally.hpp"

namespace pvg::image_test {
namespace {

using cortexm::console;

// The core's exp, log and sincos (Math<float>: math/float_functions.hpp, inlined into the tick)
// and newlib's, for comparison.
__attribute__((noipa)) float call_exp_f32(float x) noexcept { return math::exp_f32(x); }
__attribute__((noipa)) float call_log_f32(float x) noexcept { return math::log_f32(x); }
__attribute__((noipa)) float call_exp_nonpositive_f32(float x) noexcept { return math::exp_nonpositive_f32(x); }
__attribute__((noipa)) float call_expf(float x) noexcept { return std::exp(x); }
__attribute__((noipa)) float call_logf(float x) noexcept { return std::log(x); }
// sin + cos: one value out, so that call_cost can count the pair.
__attribute__((noipa)) float call_sincos_f32(float x) noexcept {
  float s = 0.0f, c = 0.0f;
  math::sincos_f32(x, s, c);
  return s + c;
}
__attribute__((noipa)) float call_sinf(float x) noexcept { return std::sin(x); }
__attribute__((noipa)) float call_cosf(float x) noexcept { return std::cos(x); }
__attribute__((noipa)) float call_sqrtf(float x) noexcept { return std::sqrt(x); }
__attribute__((noipa)) float call_nothing(float x) noexcept { return x; }

}  // namespace

void print_breakdown(const fwdata::Scenario& sc, Engine& engine, const TickCounter& counter) noexcept {
  using S = float;
  constexpr int D = Engine::kMaxDof;
  Stage fk{"forward_kinematics (7 joints, 7 sincos_f32)"}, jacobian{"geometric_jacobian + ẋ_r = J q̇"},
      gravity{"gravity_torques"}, gmr{"evaluate_gmr, all guides (16 exp each)"},
      cart{"step_cart, all guides"}, likelihood{"Cholesky3 + solve + |y|² + √det, all guides"},
      blend{"blend_weights (the logs of √det, the exps)"}, resultant{"Σ w F, cap_force, g + Jᵀ F, limit_torque_step"}, whole{"whole tick"};
  const Engine::Params& p = engine.params();
  const int states = kBreakdownStates < sc.step_count ? kBreakdownStates : sc.step_count;
  for (int k = 0; k < states; ++k) {
    const fwdata::Input& in = sc.inputs[k];
    prepare_step(engine, in, k == 0);
    const Engine::JointVector q = joint_positions(in);
    const Engine::JointVector qd = joint_velocities(in);
    keep(q);
    keep(qd);
    std::uint32_t m = counter.begin();
    const ChainPose<S, D> pose = forward_kinematics(engine.chain(), q);
    fk.total += counter.instructions_since(m);
    keep(pose);
    m = counter.begin();
    const Eigen::Matrix<S, 6, D> jac = geometric_jacobian(engine.chain(), pose);
    const Eigen::Matrix<S, 3, D> jac_lin = jac.template topRows<3>();
    const Vec3<S> hand_vel = jac_lin * qd;
    jacobian.total += counter.instructions_since(m);
    keep(jac_lin);
    keep(hand_vel);
    m = counter.begin();
    const VecN<S, D> g = gravity_torques(engine.chain(), pose);
    gravity.total += counter.instructions_since(m);
    keep(g);

    std::array<GmrSample<S>, Engine::kMaxGuides> rails{};
    std::array<CartStep<S>, Engine::kMaxGuides> steps{};
    std::array<GuideLikelihood<S>, Engine::kMaxGuides> lik{};
    const int guides = engine.guide_count();
    const S dt = engine.tick_period_s();
    m = counter.begin();
    for (int n = 0; n < guides; ++n) {
      rails[static_cast<std::size_t>(n)] = evaluate_gmr(engine.guide(n), in.phase[n], p.cov_floor_m2);
    }
    gmr.total += counter.instructions_since(m);
    keep(rails);
    m = counter.begin();
    for (int n = 0; n < guides; ++n) {
      const auto i = static_cast<std::size_t>(n);
      steps[i] = step_cart(rails[i], in.phase[n], pose.tool_position, hand_vel, p.stiffness_n_per_m,
                           p.damping_ns_per_m, p.phase_regularisation_ns, p.max_phase_rate_per_s, dt);
    }
    cart.total += counter.instructions_since(m);
    keep(steps);
    m = counter.begin();
    for (int n = 0; n < guides; ++n) {
      const auto i = static_cast<std::size_t>(n);
      const Cholesky3<S> chol = Cholesky3<S>::factor(rails[i].cov, S(0));
      const Vec3<S> y = chol.solve_lower(Vec3<S>(pose.tool_position - rails[i].mean));
      lik[i] = {y.squaredNorm(), chol.sqrt_det(), chol.ok};
    }
    likelihood.total += counter.instructions_since(m);
    keep(lik);
    m = counter.begin();
    const auto w = blend_weights<S, Engine::kMaxGuides>(lik, guides, static_cast<GuideMode>(in.mode));
    blend.total += counter.instructions_since(m);
    keep(w);
    m = counter.begin();
    Vec3<S> force = weighted_force(w, steps, guides);
    TickFaults faults;
    force = cap_force(force, p.force_cap_n, faults);
    const Engine::JointVector wanted = g + jac_lin.transpose() * force;
    const Engine::JointVector tau = limit_torque_step(wanted, g, D, p.torque_step_cap_nm, faults);
    resultant.total += counter.instructions_since(m);
    keep(tau);
    m = counter.begin();
    const Engine::Output& out = engine.tick(q, qd);
    whole.total += counter.instructions_since(m);
    keep(out);
  }
  auto& c = console();
  c.text("breakdown ").text(sc.name).text(" (mean of ").dec(states).text(" states, instructions per tick)").endl();
  print_stage_table({&fk, &jacobian, &gravity, &gmr, &cart, &likelihood, &blend, &resultant}, whole, states);
}

// Instructions of one call of f(x), less those of calling a function that does nothing.
static std::uint32_t call_cost(const TickCounter& counter, float (*f)(float) noexcept, float x) noexcept {
  std::uint32_t m = counter.begin();
  keep(f(x));
  const std::uint32_t with = counter.instructions_since(m);
  m = counter.begin();
  keep(call_nothing(x));
  const std::uint32_t without = counter.instructions_since(m);
  return with > without ? with - without : 0u;
}

void check_exp_log_cost(const TickCounter& counter, Checks& checks) noexcept {
  // The tick's arguments: the softmax maxima 0, responsibilities down to −78, the blend,
  // the soft factors' subnormal results near −100; and the range's ends.
  static constexpr float kExpArgs[] = {0.0f, -1.0e-30f, -0.3f, -5.0f, -78.0f, -90.0f, -100.5f, -103.9f, 10.0f, 88.7f};
  static constexpr float kLogArgs[] = {1.0f, 9.0e-3f, 2.5e-5f, 0.7f, 1.4f, 3.0e10f};
  // SysTick counts 1.6 per instruction, so one count more or less is the counter's grain.
  const auto same = [](std::uint32_t a, std::uint32_t b) { return a <= b + 1 && b <= a + 1; };
  const std::uint32_t exp_cost = call_cost(counter, call_exp_f32, kExpArgs[0]);
  bool exp_same = true;
  for (const float x : kExpArgs) exp_same = exp_same && same(call_cost(counter, call_exp_f32, x), exp_cost);
  const std::uint32_t log_cost = call_cost(counter, call_log_f32, kLogArgs[0]);
  bool log_same = true;
  for (const float x : kLogArgs) log_same = log_same && same(call_cost(counter, call_log_f32, x), log_cost);
  console().text("  exp_f32: ").udec(exp_cost).text(" instructions for every x in range; log_f32: ").udec(log_cost)
      .text(" for every normal x").endl();
  checks.check(exp_same, "exp_f32 costs the same (±1) for every argument in range");
  checks.check(log_same, "log_f32 costs the same (±1) for every normal argument");
  checks.check(call_cost(counter, call_exp_f32, -110.0f) < exp_cost, "exp_f32's underflow costs less than its range");
  // The tick's own exp (x <= 0): the same for every argument it takes, subnormal results too.
  const std::uint32_t exp_tick_cost = call_cost(counter, call_exp_nonpositive_f32, kExpArgs[0]);
  bool exp_tick_same = true;
  for (const float x : kExpArgs) {
    if (x <= 0.0f) exp_tick_same = exp_tick_same && same(call_cost(counter, call_exp_nonpositive_f32, x), exp_tick_cost);
  }
  console().text("  exp_nonpositive_f32: ").udec(exp_tick_cost).text(" instructions for every x in [-103.97, 0]").endl();
  checks.check(exp_tick_same, "exp_nonpositive_f32 costs the same (±1) for every argument in range");
  // sincos_f32 has no branch: every angle the chain passes (|x| <= 64), every quadrant.
  static constexpr float kAngles[] = {0.0f, 0.5f, -0.8f, 2.9f, -3.1f, 4.0f, 40.0f, -63.9f};
  const std::uint32_t trig_cost = call_cost(counter, call_sincos_f32, kAngles[0]);
  bool trig_same = true;
  for (const float x : kAngles) trig_same = trig_same && same(call_cost(counter, call_sincos_f32, x), trig_cost);
  console().text("  sincos_f32: ").udec(trig_cost).text(" instructions for every angle (sin and cos, and their sum)").endl();
  checks.check(trig_same, "sincos_f32 costs the same (±1) for every angle");
}

void print_math_costs(const TickCounter& counter) noexcept {
  const auto cost = [&](float (*f)(float) noexcept, float x) { return call_cost(counter, f, x); };
  struct Probe {
    const char* name;
    float (*f)(float) noexcept;
    float x;
    const char* path;
  };
  static constexpr Probe kProbes[] = {
      {"exp_f32", call_exp_f32, 0.0f, "the core's exp: the softmax maximum"},
      {"exp_f32", call_exp_f32, -0.3f, "in range: the same instructions for every x"},
      {"exp_f32", call_exp_f32, -5.0f, "in range"},
      {"exp_f32", call_exp_f32, -90.0f, "in range, subnormal result"},
      {"exp_f32", call_exp_f32, -110.0f, "x < -103.97: 0 at once"},
      {"exp_nonpositive_f32", call_exp_nonpositive_f32, -5.0f, "the tick's exp (x <= 0): exp_f32's value"},
      {"exp_nonpositive_f32", call_exp_nonpositive_f32, -90.0f, "subnormal result"},
      {"log_f32", call_log_f32, 1.0f, "the core's log"},
      {"log_f32", call_log_f32, 9.0e-3f, "normal x (the tick's pivots)"},
      {"log_f32", call_log_f32, 1.0e-39f, "subnormal x (one scaling more)"},
      {"sincos_f32", call_sincos_f32, 2.9f, "the core's sin and cos (+ 1 add): every |x| <= 64"},
      {"expf", call_expf, 0.0f, "newlib: |x| < 2^-28: 1 + x"},
      {"expf", call_expf, -0.3f, "|x| <= ln2/2: no reduction"},
      {"expf", call_expf, -5.0f, "reduced, normal result"},
      {"expf", call_expf, -90.0f, "reduced, subnormal result (slowest)"},
      {"expf", call_expf, -110.0f, "underflow to 0"},
      {"logf", call_logf, 1.0f, "x = 1"},
      {"logf", call_logf, 9.0e-3f, "normal x (the tick's pivots)"},
      {"logf", call_logf, 1.0e-39f, "subnormal x (slowest)"},
      {"sinf", call_sinf, 0.5f, "|x| < pi/4"},
      {"sinf", call_sinf, 2.9f, "|x| < ~200: Cody-Waite reduction"},
      {"sinf", call_sinf, 6283.0f, "large |x|: Payne-Hanek reduction"},
      {"cosf", call_cosf, 0.5f, "|x| < pi/4"},
      {"cosf", call_cosf, 2.9f, "|x| < ~200: Cody-Waite reduction"},
      {"cosf", call_cosf, 6283.0f, "large |x|: Payne-Hanek reduction"},
      {"sqrtf", call_sqrtf, 2.0f, "VSQRT (FPU) or soft"},
  };
  auto& c = console();
  c.text("libm costs (instructions per call, call overhead excluded)").endl();
  for (const Probe& p : kProbes) {
    c.text("  ").text(p.name).text("(").real(p.x).text(") ").udec(cost(p.f, p.x)).text("  ").text(p.path).endl();
  }
}

}  // namespace pvg::image_test
