// Training benchmarks (built, not run by ctest). Release preset:
//   cmake --build --preset host-release -j2 && ./build/host-release/tests/train/bench_train
// Each prints its figure next to the peers measured on this kind of machine
// (/work/shared/design/REFERENCE-FIGURES.md) and pvg's target.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstdlib>
#include <string>

#include "pvg/host/guide_set.hpp"
#include "pvg/host/train/csv_reader.hpp"
#include "pvg/host/train/distance_matrix.hpp"
#include "pvg/host/train/model_selection.hpp"
#include "pvg/host/train/parallel.hpp"
#include "pvg/host/train/report.hpp"
#include "pvg/host/train/trainer.hpp"
#include "support.hpp"

namespace {

using namespace pvg;
using namespace pvg::host::train;

// Peers (REFERENCE-FIGURES.md, 2 vCPU Debian 12).
constexpr double kDtaiWindow2ThreadsS = 3.25, kDtaiWindowSerialS = 4.35;
constexpr double kDtaiFull2ThreadsS = 16.6;
constexpr double kSklearnEmS = 0.10, kSklearnBicSweepS = 3.2;
constexpr double kSklearnHeldOutGap = -6.6031 - (-6.6009);  // its held-out LL minus the true model's

constexpr std::size_t kDtwSeries = 100, kDtwLength = 1000;

const std::vector<Series>& walks() {
  static const std::vector<Series> w = [] {
    Rng rng(20261214);
    std::vector<Series> v;
    for (std::size_t i = 0; i < kDtwSeries; ++i) v.push_back(test::random_walk(kDtwLength, rng));
    return v;
  }();
  return w;
}

void BM_DtwMatrix(benchmark::State& state) {
  const int threads = static_cast<int>(state.range(0));
  const double band = static_cast<double>(state.range(1)) / 100.0;
  const DtwIndex index(walks(), band, threads);
  std::size_t cells = 0;
  const std::size_t w = window_for_fraction(kDtwLength, band);
  for (std::size_t i = 0; i < kDtwLength; ++i) cells += std::min(kDtwLength - 1, i + w) - (i > w ? i - w : 0) + 1;
  for (auto _ : state) {
    const DistanceMatrix m = index.matrix();
    benchmark::DoNotOptimize(m.distance_m.data());
  }
  const double pairs = static_cast<double>(kDtwSeries * (kDtwSeries - 1) / 2);
  state.counters["pairs"] = pairs;
  state.counters["ns_per_cell"] = benchmark::Counter(pairs * static_cast<double>(cells) * 1e-9,
                                                     benchmark::Counter::kIsIterationInvariantRate |
                                                         benchmark::Counter::kInvert);
  const bool full = band >= 1.0;
  const double peer = full ? kDtaiFull2ThreadsS : (threads == 1 ? kDtaiWindowSerialS : kDtaiWindow2ThreadsS);
  state.SetLabel(std::string("dtaidistance ") + (full ? "full" : "window 10%") +
                 (threads == 1 ? " serial " : " 2 threads ") + std::to_string(peer).substr(0, 5) +
                 " s; target >= 2x faster");
}
BENCHMARK(BM_DtwMatrix)
    ->Args({2, 10})
    ->Args({1, 10})
    ->Args({2, 100})
    ->ArgNames({"threads", "band%"})
    ->UseRealTime()
    ->MeasureProcessCPUTime()
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1)
    ->Repetitions(3)
    ->ReportAggregatesOnly(true);

struct EmData {
  host::Gmm4 truth;
  Points4 train, held_out;
};

void dump(const Points4& pts, const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (f == nullptr) return;
  for (const auto& p : pts) std::fprintf(f, "%.17g,%.17g,%.17g,%.17g\n", p(0), p(1), p(2), p(3));
  std::fclose(f);
}

// With PVG_BENCH_DUMP=<folder> the EM data is also written there (em_train.csv,
// em_held_out.csv) for tests/train/peer_sklearn.py to run scikit-learn on the same points.
const EmData& em_data() {
  static const EmData d = [] {
    Rng rng(5);
    EmData out;
    out.truth = test::known_gmm(5, 5.0, rng);
    out.train = test::sample_gmm(out.truth, 20000, rng);
    out.held_out = test::sample_gmm(out.truth, 20000, rng);
    if (const char* dir = std::getenv("PVG_BENCH_DUMP")) {
      dump(out.train, std::string(dir) + "/em_train.csv");
      dump(out.held_out, std::string(dir) + "/em_held_out.csv");
    }
    return out;
  }();
  return d;
}

void BM_EmFit(benchmark::State& state) {
  const EmData& d = em_data();
  EmOptions opt;
  opt.threads = static_cast<int>(state.range(0));
  EmFit fit;
  for (auto _ : state) {
    fit = fit_gmm(d.train, 5, EmInit::kmeans_plus_plus, 1, opt);
    benchmark::DoNotOptimize(fit.log_likelihood);
  }
  const auto n = static_cast<double>(d.held_out.size());
  const double held = host::train::gmm_log_likelihood(fit.gmm, d.held_out) / n;
  const double truth = host::train::gmm_log_likelihood(d.truth, d.held_out) / n;
  state.counters["iterations"] = fit.iterations;
  state.counters["heldout_ll"] = held;
  state.counters["true_ll"] = truth;
  state.counters["gap"] = held - truth;
  char label[160];
  std::snprintf(label, sizeof label, "sklearn %.2f s, gap %.4f; target <= %.3f s, gap >= %.4f", kSklearnEmS,
                kSklearnHeldOutGap, kSklearnEmS / 3, kSklearnHeldOutGap);
  state.SetLabel(label);
}
BENCHMARK(BM_EmFit)
    ->Arg(1)
    ->Arg(2)
    ->ArgName("threads")
    ->UseRealTime()
    ->MeasureProcessCPUTime()
    ->Unit(benchmark::kMillisecond)
    ->Repetitions(5)
    ->ReportAggregatesOnly(true);

void BM_BicSweep(benchmark::State& state) {
  const EmData& d = em_data();
  SelectionOptions o;
  o.min_gaussians = 1;
  o.max_gaussians = 16;
  o.restarts = static_cast<int>(state.range(0));
  o.phase_slices_first = false;
  o.check_gmr = false;
  o.threads = 0;
  Selection sel;
  for (auto _ : state) {
    sel = select_gaussians(d.train, o);
    benchmark::DoNotOptimize(sel.chosen);
  }
  const auto n = static_cast<double>(d.held_out.size());
  const double held = host::train::gmm_log_likelihood(sel.fit.gmm, d.held_out) / n;
  const double truth = host::train::gmm_log_likelihood(d.truth, d.held_out) / n;
  state.counters["chosen"] = sel.chosen;
  state.counters["heldout_ll"] = held;
  state.counters["true_ll"] = truth;
  state.counters["gap"] = held - truth;
  char label[160];
  std::snprintf(label, sizeof label, "sklearn 1 fit each %.1f s, min at 5; target <= %.2f s", kSklearnBicSweepS,
                kSklearnBicSweepS / 3);
  state.SetLabel(label);
}
BENCHMARK(BM_BicSweep)
    ->Arg(1)
    ->Arg(3)
    ->ArgName("restarts")
    ->UseRealTime()
    ->MeasureProcessCPUTime()
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1)
    ->Repetitions(3)
    ->ReportAggregatesOnly(true);

void BM_TrainBundled(benchmark::State& state) {
  const std::string dir = std::string(PVG_DATA_DIR) + "/demos";
  std::size_t guides = 0;
  for (auto _ : state) {
    const DemoSet demos = read_demonstrations({dir});
    TrainOptions o;
    const TrainResult r = train_guides(demos, o);
    const std::string a = host::guide_set_to_json(r.guides);
    const std::string b = report_to_json(r);
    benchmark::DoNotOptimize(a.data());
    benchmark::DoNotOptimize(b.data());
    guides = r.guides.guides.size();
  }
  state.counters["guides"] = static_cast<double>(guides);
  state.SetLabel("read + train + serialise host/data/demos, all cores");
}
BENCHMARK(BM_TrainBundled)
    ->UseRealTime()
    ->MeasureProcessCPUTime()
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1)
    ->Repetitions(3)
    ->ReportAggregatesOnly(true);

}  // namespace

BENCHMARK_MAIN();
