// One GMR evaluation (eq. 18–20: responsibilities, mean, its derivative, covariance) at
// the default limit of 16 Gaussians, per scalar: the worst-case content's first guide
// (tools/fwdata, the Cortex-M timing images' guides) at 64 phases across [0, 1], each
// iteration one evaluation. Built, not run by ctest (it prints numbers):
//   build/host-release/tests/timing/pvg_gmr_bench
#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstdlib>
#include <string>

#include "content.hpp"
#include "pvg/gmr/evaluate.hpp"

namespace {

using namespace pvg;

const fwdata::Content& content() {
  static const fwdata::Content c = [] {
    host::UrdfChain robot;
    host::UrdfError err;
    if (!host::load_urdf_chain(std::string(PVG_DATA_DIR) + "/robots/panda_like.urdf", "panda_link0", "panda_tcp",
                               robot, err)) {
      std::fprintf(stderr, "%s\n", err.message.c_str());
      std::exit(1);
    }
    fwdata::Content out;
    if (std::string e = fwdata::worst_case_content(robot, fwdata::WorstCaseLayout{}, out); !e.empty()) {
      std::fprintf(stderr, "%s\n", e.c_str());
      std::exit(1);
    }
    return out;
  }();
  return c;
}

template <typename S>
void BM_EvaluateGmr(benchmark::State& state) {
  const GmrModel<S, config::kMaxGaussians> model = convert_model<S>(content().guides.front());
  const S floor = static_cast<S>(content().params.cov_floor_m2);
  int k = 0;
  for (auto _ : state) {
    const S s = static_cast<S>(k) / S(63);
    benchmark::DoNotOptimize(evaluate_gmr(model, s, floor));
    k = (k + 1) & 63;
  }
  state.SetLabel(std::to_string(model.count) + " Gaussians");
}
BENCHMARK(BM_EvaluateGmr<double>);
BENCHMARK(BM_EvaluateGmr<float>);

}  // namespace

BENCHMARK_MAIN();
