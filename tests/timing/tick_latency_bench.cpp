// Host tick-latency benchmark (not a ctest: it prints numbers). Runs ≥ 10⁶ worst-case
// ticks — every limit full (8 guides × 16 Gaussians × 7 joints), soft mode, the hand
// 13–14 σ from every guide, the scenario the Cortex-M timing image uses — through
//   1. the core, GuideEngine<float> (the M4F firmware's scalar),
//   2. the core, GuideEngine<double>,
//   3. NaiveController: the same equations written straightforwardly with dynamic Eigen
//      doubles (heap temporaries everywhere),
//   4. FixedController: the same equations as a competent engineer would write them with
//      fixed-size Eigen doubles and no heap (fixed_controller.hpp says what differs),
// and, on x86, the float core again with the SSE control register's flush-to-zero and
// denormals-are-zero bits set (timing only: the soft factors then flush to 0, so the
// results differ; the host target leaves MXCSR at its IEEE default, docs/timing.md),
// timing each tick with steady_clock, and prints median, p99, p99.99 and maximum side by
// side, and the core double's speed-up over each plain one. First checks that both plain
// controllers compute what the core computes.
//
//   build/host-release/tests/timing/pvg_tick_latency_bench [--ticks N]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#if defined(__SSE__)
#include <xmmintrin.h>
#endif

#include "content.hpp"
#include "fixed_controller.hpp"
#include "naive_controller.hpp"
#include "scenarios.hpp"

namespace {

using namespace pvg;
using Clock = std::chrono::steady_clock;
using fwdata::StepInput;

struct Stats {
  double median, p99, p9999, max, mean;
};

Stats summarise(std::vector<double>& ns) {
  std::sort(ns.begin(), ns.end());
  const auto at = [&](double p) {
    const auto r = static_cast<std::size_t>(std::ceil(p * static_cast<double>(ns.size())));
    return ns[std::min(ns.size() - 1, r == 0 ? 0 : r - 1)];
  };
  double sum = 0;
  for (double v : ns) sum += v;
  return {at(0.5), at(0.99), at(0.9999), ns.back(), sum / static_cast<double>(ns.size())};
}

template <typename Tick>
std::vector<double> time_ticks(const std::vector<StepInput>& states, long ticks, Tick&& tick) {
  std::vector<double> ns(static_cast<std::size_t>(ticks));
  for (long k = 0; k < ticks; ++k) {
    const StepInput& in = states[static_cast<std::size_t>(k) % states.size()];
    ns[static_cast<std::size_t>(k)] = tick(in, k);
  }
  return ns;
}

double elapsed_ns(Clock::time_point a, Clock::time_point b) {
  return static_cast<double>(std::chrono::duration_cast<std::chrono::nanoseconds>(b - a).count());
}

template <typename S>
struct CoreRunner {
  GuideEngine<S> engine;
  typename GuideEngine<S>::JointVector q, qd;

  CoreRunner(const fwdata::Content& c) {
    if (engine.configure(convert_params<S>(c.params), convert_chain<S>(c.chain)) != Status::ok) std::abort();
    for (const auto& g : c.guides) {
      if (engine.add_guide(convert_model<S>(g)) != Status::ok) std::abort();
    }
  }
  double tick(const StepInput& in, long k) {
    if (k == 0) engine.reset();
    engine.set_mode(in.mode);
    if ((in.flags & fwdata::kSetPhasesBefore) != 0) {
      for (int n = 0; n < engine.guide_count(); ++n) engine.set_phase(n, static_cast<S>(in.phase[static_cast<std::size_t>(n)]));
    }
    for (int j = 0; j < GuideEngine<S>::kMaxDof; ++j) {
      q(j) = static_cast<S>(in.q_rad[static_cast<std::size_t>(j)]);
      qd(j) = static_cast<S>(in.qd_radps[static_cast<std::size_t>(j)]);
    }
    const auto t0 = Clock::now();
    const auto& out = engine.tick(q, qd);
    const auto t1 = Clock::now();
    sink += static_cast<double>(out.torque_nm(0));
    return elapsed_ns(t0, t1);
  }
  double sink = 0;
};

struct NaiveRunner {
  bench::NaiveController controller;
  Eigen::VectorXd q, qd;

  NaiveRunner(const fwdata::Content& c, const std::vector<GmrModel<double, config::kMaxGaussians>>& models)
      : controller(convert_chain<double>(c.chain), models, convert_params<double>(c.params)),
        q(c.chain.dof),
        qd(c.chain.dof) {}
  double tick(const StepInput& in, long k) {
    if (k == 0) controller.reset();
    controller.set_mode(in.mode);
    if ((in.flags & fwdata::kSetPhasesBefore) != 0) {
      for (int n = 0; n < config::kMaxGuides; ++n) controller.set_phase(n, in.phase[static_cast<std::size_t>(n)]);
    }
    for (int j = 0; j < q.size(); ++j) {
      q(j) = in.q_rad[static_cast<std::size_t>(j)];
      qd(j) = in.qd_radps[static_cast<std::size_t>(j)];
    }
    const auto t0 = Clock::now();
    const auto& out = controller.tick(q, qd);
    const auto t1 = Clock::now();
    sink += out.torque_nm(0);
    return elapsed_ns(t0, t1);
  }
  double sink = 0;
};

struct FixedRunner {
  bench::FixedController controller;
  bench::FixedController::JointVector q, qd;

  FixedRunner(const fwdata::Content& c, const std::vector<GmrModel<double, config::kMaxGaussians>>& models)
      : controller(convert_chain<double>(c.chain), models, convert_params<double>(c.params)) {}
  double tick(const StepInput& in, long k) {
    if (k == 0) controller.reset();
    controller.set_mode(in.mode);
    if ((in.flags & fwdata::kSetPhasesBefore) != 0) {
      for (int n = 0; n < config::kMaxGuides; ++n) controller.set_phase(n, in.phase[static_cast<std::size_t>(n)]);
    }
    for (int j = 0; j < q.size(); ++j) {
      q(j) = in.q_rad[static_cast<std::size_t>(j)];
      qd(j) = in.qd_radps[static_cast<std::size_t>(j)];
    }
    const auto t0 = Clock::now();
    const auto& out = controller.tick(q, qd);
    const auto t1 = Clock::now();
    sink += out.torque_nm(0);
    return elapsed_ns(t0, t1);
  }
  double sink = 0;
};

}  // namespace

int main(int argc, char** argv) {
  long ticks = 1'000'000;
  for (int i = 1; i + 1 < argc; ++i) {
    if (std::strcmp(argv[i], "--ticks") == 0) ticks = std::atol(argv[i + 1]);
  }
  if (ticks < 1) {
    std::fprintf(stderr, "usage: %s [--ticks N]  (N >= 1)\n", argv[0]);
    return 2;
  }
  host::UrdfChain robot;
  host::UrdfError err;
  if (!host::load_urdf_chain(std::string(PVG_DATA_DIR) + "/robots/panda_like.urdf", "panda_link0", "panda_tcp",
                             robot, err)) {
    std::fprintf(stderr, "%s\n", err.message.c_str());
    return 1;
  }
  const fwdata::WorstCaseLayout layout;
  fwdata::Content content;
  if (std::string e = fwdata::worst_case_content(robot, layout, content); !e.empty()) {
    std::fprintf(stderr, "%s\n", e.c_str());
    return 1;
  }
  const fwdata::Scenario sc = fwdata::worst_case_script(layout, 0, GuideMode::soft, 1000, false);
  std::vector<GmrModel<double, config::kMaxGaussians>> models;
  for (const auto& g : content.guides) models.push_back(convert_model<double>(g));

  // Same equations: the naive controller against the core's double engine, on the timed
  // scenario and on two where the guide forces are large (hard mode; moving along a guide).
  double worst_torque_nm = 0, worst_force_n = 0, largest_force_n = 0;
  double fixed_torque_nm = 0, fixed_force_n = 0;
  for (const fwdata::Scenario& check :
       {sc, fwdata::worst_case_script(layout, 0, GuideMode::hard, 1000, false),
        fwdata::typical_script(robot, content, 0, 1000, fwdata::worst_case_pose(layout))}) {
    CoreRunner<double> core(content);
    NaiveRunner naive(content, models);
    FixedRunner fixed(content, models);
    for (long k = 0; k < static_cast<long>(check.inputs.size()); ++k) {
      const StepInput& in = check.inputs[static_cast<std::size_t>(k)];
      core.tick(in, k);
      naive.tick(in, k);
      fixed.tick(in, k);
      const auto& a = core.engine.last_output();
      const auto& b = naive.controller.last_output();
      const auto& c = fixed.controller.last_output();
      for (int j = 0; j < config::kMaxDof; ++j) {
        worst_torque_nm = std::max(worst_torque_nm, std::fabs(a.torque_nm(j) - b.torque_nm(j)));
        fixed_torque_nm = std::max(fixed_torque_nm, std::fabs(a.torque_nm(j) - c.torque_nm(j)));
      }
      for (int i = 0; i < 3; ++i) {
        worst_force_n = std::max(worst_force_n, std::fabs(a.force_n(i) - b.force_n(i)));
        fixed_force_n = std::max(fixed_force_n, std::fabs(a.force_n(i) - c.force_n(i)));
        largest_force_n = std::max(largest_force_n, std::fabs(a.force_n(i)));
      }
    }
  }
  std::printf("naive vs core double (3 scenarios x 1000 ticks, |F| up to %.1f N): max |dtorque| %.3g Nm, "
              "max |dforce| %.3g N\n", largest_force_n, worst_torque_nm, worst_force_n);
  std::printf("fixed vs core double (the same): max |dtorque| %.3g Nm, max |dforce| %.3g N\n", fixed_torque_nm,
              fixed_force_n);
  if (!(worst_torque_nm < 1e-9 && worst_force_n < 1e-9 && largest_force_n > 1.0)) {
    std::fprintf(stderr, "the naive controller does not compute what the core computes\n");
    return 1;
  }
  if (!(fixed_torque_nm < 1e-9 && fixed_force_n < 1e-9)) {
    std::fprintf(stderr, "the fixed-size controller does not compute what the core computes\n");
    return 1;
  }

  double clock_ns;
  {
    std::vector<double> empty(100000);
    for (double& v : empty) {
      const auto t0 = Clock::now();
      v = elapsed_ns(t0, Clock::now());
    }
    clock_ns = summarise(empty).median;
  }

  struct Row {
    const char* name;
    Stats stats;
  };
  std::vector<Row> rows;
  {
    CoreRunner<float> r(content);
    auto ns = time_ticks(sc.inputs, ticks, [&](const StepInput& in, long k) { return r.tick(in, k); });
    rows.push_back({"core GuideEngine<float>", summarise(ns)});
  }
  {
    CoreRunner<double> r(content);
    auto ns = time_ticks(sc.inputs, ticks, [&](const StepInput& in, long k) { return r.tick(in, k); });
    rows.push_back({"core GuideEngine<double>", summarise(ns)});
  }
  {
    NaiveRunner r(content, models);
    auto ns = time_ticks(sc.inputs, ticks, [&](const StepInput& in, long k) { return r.tick(in, k); });
    rows.push_back({"naive dynamic-Eigen double", summarise(ns)});
  }
  {
    FixedRunner r(content, models);
    auto ns = time_ticks(sc.inputs, ticks, [&](const StepInput& in, long k) { return r.tick(in, k); });
    rows.push_back({"plain fixed-size-Eigen double", summarise(ns)});
  }
#if defined(__SSE__)
  {
    const unsigned saved = _mm_getcsr();
    _mm_setcsr(saved | 0x8040u);  // FTZ (bit 15) | DAZ (bit 6)
    CoreRunner<float> r(content);
    auto ns = time_ticks(sc.inputs, ticks, [&](const StepInput& in, long k) { return r.tick(in, k); });
    _mm_setcsr(saved);
    rows.push_back({"core float, FTZ+DAZ (timing)", summarise(ns)});
  }
#endif

  std::printf("tick latency, worst case: %d guides x %d Gaussians x %d joints, soft mode, hand 13-14 sigma from "
              "every guide; %ld ticks each (%zu distinct states); steady_clock, read cost %.0f ns included\n",
              config::kMaxGuides, config::kMaxGaussians, config::kMaxDof, ticks, sc.inputs.size(), clock_ns);
  std::printf("%-30s %10s %10s %10s %10s %10s\n", "implementation [ns]", "median", "p99", "p99.99", "max", "mean");
  for (const Row& r : rows) {
    std::printf("%-30s %10.0f %10.0f %10.0f %10.0f %10.0f\n", r.name, r.stats.median, r.stats.p99, r.stats.p9999,
                r.stats.max, r.stats.mean);
  }
  const double core_double = rows[1].stats.median;
  std::printf("core double median speed-up: %.2fx the dynamic-Eigen one, %.2fx the fixed-size-Eigen one\n",
              rows[2].stats.median / core_double, rows[3].stats.median / core_double);
  return 0;
}
