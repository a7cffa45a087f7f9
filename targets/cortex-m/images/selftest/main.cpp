// Self-test image: the real core on this board, against the host — GuideEngine<float> on
// the M4F within the tolerances below; on the M3 (PVG_CORE_FIXED) GuideEngine<fixed::Scalar>
// bit for bit against the host's fixed-point engine (integer arithmetic: any difference is
// a fault of the code generation, the runtime or the data as linked in). For every
// scenario pvg-fwdata generated (the bundled arm and guides along, between and away
// from the guides in all three modes; the worst-case set at every limit), the image
// replays the joint states through GuideEngine<float> and compares each tick's torques,
// force, phases, weights and fault bits with what the host's float engine computed.
// One check per tick; prints "N passed, N failed" and exits with the failed count.
#include <cmath>

#include "checks.hpp"
#include "pvg/board/board.hpp"
#include "pvg/cortexm/console.hpp"
#include "pvg/cortexm/runtime.hpp"
#include "test_content.hpp"

namespace {

using namespace pvg;
using image_test::Engine;
using cortexm::console;

#if !PVG_CORE_FIXED
// Board and host run the same float code but different libms (newlib's fdlibm-derived
// expf/logf/sinf/cosf vs glibc's, each within about 1 ulp) and the board's compiler may
// fuse a multiply and an add (VFMA), so the two differ by a few ulp; these bounds are
// what a few ulp become in each output:
// - phase: a few ulp of s ≤ 1 (ulp 6e-8 just below 1);
// - force: the cart velocity is J·(s_next − s)/dt, so one ulp of s is B·|J|·6e-8/1e-3
//   ≈ 40 N s/m · 1 m · 6e-5 /s ≈ 2.4e-3 N; allow about four;
// - torque: Jᵀ·ΔF with |J| ≲ 1 m;
// - weight: softmax of −½(d² + log|Σ|) with d² up to ~200 in the worst case: a relative
//   rounding of ~1e-6 in d² shifts a weight by ~1e-4·w.
// What this catches is what differs between board and host: code generation, the FPU
// and libm, the runtime (.data/.bss, constructors, stack, alignment), the data as linked
// in (a transposed matrix fails every tick by ~10⁴ tolerances). The equations themselves
// are checked on the host (tests/core: against double and KDL references).
struct Tolerance {
  float relative = 1e-4f;    // of the expected value
  float torque_nm = 1e-2f;   // absolute floor [Nm]
  float force_n = 1e-2f;     // [N]
  float phase = 2e-6f;       // [1]
  float weight = 2e-4f;      // [1]
};
constexpr Tolerance kTolerance{};

// Largest |actual − expected| per quantity over a scenario, and the largest as a
// fraction of its allowance (1 = at the limit).
struct Deviation {
  float torque_nm = 0.0f, force_n = 0.0f, phase = 0.0f, weight = 0.0f;
  float worst_ratio = 0.0f;
};

bool close(float actual, float expected, float absolute, float& largest, Deviation& dev) noexcept {
  if (std::isnan(expected)) return std::isnan(actual);
  const float diff = std::fabs(actual - expected);
  const float ratio = diff / (absolute + kTolerance.relative * std::fabs(expected));
  if (!(diff <= largest)) largest = std::isnan(diff) ? INFINITY : diff;
  if (!(ratio <= dev.worst_ratio)) dev.worst_ratio = std::isnan(ratio) ? INFINITY : ratio;
  return ratio <= 1.0f;
}

bool matches(const Engine::Output& out, const fwdata::Expected& exp, int dof, int guides, Deviation& dev) noexcept {
  bool ok = out.faults.bits == exp.faults;
  for (int j = 0; j < dof; ++j) ok &= close(out.torque_nm(j), exp.torque_nm[j], kTolerance.torque_nm, dev.torque_nm, dev);
  for (int a = 0; a < 3; ++a) ok &= close(out.force_n(a), exp.force_n[a], kTolerance.force_n, dev.force_n, dev);
  for (int n = 0; n < guides; ++n) {
    const auto i = static_cast<std::size_t>(n);
    ok &= close(out.phase[i], exp.phase[n], kTolerance.phase, dev.phase, dev);
    ok &= close(out.weight[i], exp.weight[n], kTolerance.weight, dev.weight, dev);
  }
  return ok;
}

void report_mismatch(const Engine::Output& out, const fwdata::Expected& exp, int dof, int step) noexcept {
  auto& c = console();
  c.text("  step ").dec(step).text(": faults ").hex(out.faults.bits, 4).text(" expected ").hex(exp.faults, 4).endl();
  for (int j = 0; j < dof; ++j) {
    c.text("    torque[").dec(j).text("] ").real(out.torque_nm(j)).text(" expected ").real(exp.torque_nm[j]).endl();
  }
  for (int a = 0; a < 3; ++a) c.text("    force[").dec(a).text("] ").real(out.force_n(a)).text(" expected ").real(exp.force_n[a]).endl();
}

#endif

Engine g_engine;  // ~10 KiB of guides: static, not on the stack

#if PVG_CORE_FIXED
bool matches_fixed(const Engine::Output& out, const fwdata::ExpectedFixed& exp, int dof, int guides) noexcept {
  bool ok = out.faults.bits == exp.faults;
  for (int j = 0; j < dof; ++j) ok = ok && out.torque_nm(j).raw() == exp.torque_raw[j];
  for (int a = 0; a < 3; ++a) ok = ok && out.force_n(a).raw() == exp.force_raw[a];
  for (int n = 0; n < guides; ++n) {
    ok = ok && out.phase[static_cast<std::size_t>(n)].raw() == exp.phase_raw[n] &&
         out.weight[static_cast<std::size_t>(n)].raw() == exp.weight_raw[n];
  }
  return ok;
}

void report_fixed(const Engine::Output& out, const fwdata::ExpectedFixed& exp, int dof, int step) noexcept {
  auto& c = console();
  c.text("  step ").dec(step).text(": faults ").hex(out.faults.bits, 4).text(" expected ").hex(exp.faults, 4).endl();
  for (int j = 0; j < dof; ++j) {
    c.text("    torque[").dec(j).text("] raw ").dec(out.torque_nm(j).raw()).text(" expected ").dec(exp.torque_raw[j]).endl();
  }
}
#endif

}  // namespace

int main() {
  console().text("self-test on ").text(board::kName).text(" (").text(board::kCore).text("): ").text(image_test::kEngineName)
      .text(", limits ")
      .dec(Engine::kMaxGuides).text(" guides x ").dec(Engine::kMaxGaussians).text(" Gaussians x ").dec(Engine::kMaxDof)
      .text(" joints").endl();
  image_test::Checks checks(false);
  for (const fwdata::Scenario* sc : fwdata::kScenarios) {
    const Status configured = image_test::configure_engine(g_engine, *sc->content);
    if (!checks.check(configured == Status::ok, sc->name)) {
      console().text("  configure: ").text(to_string(configured)).endl();
      continue;
    }
    const std::uint32_t failed_before = checks.failed();
#if PVG_CORE_FIXED
    if (!checks.check(sc->expected_fixed != nullptr, "fixed-point expected outputs generated")) continue;
    int reported_fixed = 0;
    for (int k = 0; k < sc->expected_count; ++k) {
      const fwdata::Input& in = sc->inputs[k];
      image_test::prepare_step(g_engine, in, true);
      const Engine::Output& out = g_engine.tick(image_test::joint_positions(in), image_test::joint_velocities(in));
      const bool ok = matches_fixed(out, sc->expected_fixed[k], sc->content->chain.dof, sc->content->guide_count);
      if (!checks.check(ok, sc->name) && reported_fixed++ < 1) {
        report_fixed(out, sc->expected_fixed[k], sc->content->chain.dof, k);
      }
    }
    console().text(sc->name).text(": ").dec(sc->expected_count).text(" ticks, ")
        .udec(checks.failed() - failed_before).text(" not bit-exact").endl();
#else
    Deviation dev;
    int reported = 0;
    for (int k = 0; k < sc->expected_count; ++k) {
      const fwdata::Input& in = sc->inputs[k];
      image_test::prepare_step(g_engine, in, true);
      const Engine::Output& out = g_engine.tick(image_test::joint_positions(in), image_test::joint_velocities(in));
      const bool ok = matches(out, sc->expected[k], sc->content->chain.dof, sc->content->guide_count, dev);
      if (!checks.check(ok, sc->name) && reported++ < 1) report_mismatch(out, sc->expected[k], sc->content->chain.dof, k);
    }
    console().text(sc->name).text(": ").dec(sc->expected_count).text(" ticks, ")
        .udec(checks.failed() - failed_before).text(" failed; largest deviation ").real(dev.worst_ratio)
        .text(" of tolerance").endl();
    console().text("  max |board - host|: torque ").real(dev.torque_nm).text(" Nm, force ").real(dev.force_n)
        .text(" N, phase ").real(dev.phase).text(", weight ").real(dev.weight).endl();
#endif
  }
  console().text("main stack used: ").udec(cortexm::main_stack_used_bytes()).text(" B").endl();
  return checks.summary();
}
