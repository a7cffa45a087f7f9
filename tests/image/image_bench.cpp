// Costs of the image path on the host (release build): SHA-256 throughput, validating
// and loading the largest image the default limits allow, and booting it from the
// simulated flash. Run: build/host-release/tests/image/pvg_image_bench
#include <benchmark/benchmark.h>

#include "pvg/crypto/sha256.hpp"
#include "pvg/image/slots.hpp"
#include "pvg/image/validate.hpp"
#include "pvg/target_host/simulated_nor_flash.hpp"
#include "support/synthetic_image.hpp"

namespace {

using L = pvg::DefaultLimits;

const std::vector<std::uint8_t>& largest_image() {
  static const std::vector<std::uint8_t> img =
      pvg::test::make_synthetic({.guides = L::kMaxGuides, .gaussians = L::kMaxGaussians, .dof = L::kMaxDof}).encode();
  return img;
}

void BM_Sha256(benchmark::State& state) {
  const std::vector<std::uint8_t> data(static_cast<std::size_t>(state.range(0)), 0xA5);
  for (auto _ : state) benchmark::DoNotOptimize(pvg::crypto::sha256(data));
  state.SetBytesProcessed(state.iterations() * state.range(0));
}
BENCHMARK(BM_Sha256)->Arg(64)->Arg(1024)->Arg(10808);

void BM_CheckLargestImage(benchmark::State& state) {
  const auto& img = largest_image();
  for (auto _ : state) benchmark::DoNotOptimize(pvg::image::check_image<L>(img));
  state.SetBytesProcessed(state.iterations() * static_cast<std::int64_t>(img.size()));
  state.counters["image_bytes"] = static_cast<double>(img.size());
}
BENCHMARK(BM_CheckLargestImage);

void BM_LoadLargestImage(benchmark::State& state) {
  const auto& img = largest_image();
  static pvg::image::ImageModel<L> model;
  for (auto _ : state) benchmark::DoNotOptimize(pvg::image::load_image<L>(img, model));
  state.counters["model_bytes"] = static_cast<double>(sizeof(model));
}
BENCHMARK(BM_LoadLargestImage);

void BM_BootFromSimulatedFlash(benchmark::State& state) {
  const pvg::hal::FlashGeometry g{.sector_size_bytes = 4096, .sector_count = 8, .program_unit_bytes = 8};
  pvg::target_host::SimulatedNorFlash flash(g);
  pvg::image::ImageSlots<L> slots(flash, pvg::image::split_in_halves(g));
  static pvg::image::ImageModel<L> model;
  (void)slots.boot(model);
  if (!slots.install(largest_image()).ok()) state.SkipWithError("install failed");
  for (auto _ : state) benchmark::DoNotOptimize(slots.boot(model));
}
BENCHMARK(BM_BootFromSimulatedFlash);

}  // namespace

BENCHMARK_MAIN();
