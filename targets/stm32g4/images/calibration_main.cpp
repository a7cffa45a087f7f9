// Silicon calibration for whoever has a NUCLEO-G474RE: every tick scenario of the QEMU
// M4F board's timing image (the same pvg-fwdata content and joint states, the float core)
// timed with the DWT cycle counter at 170 MHz and printed over the ST-LINK virtual COM
// port (115 200 8N1). docs/timing.md ("NUCLEO-G474RE") says how to run it and what to report.
// Two images: pvg_g474_calibration runs the tick from flash through the ART cache, as the
// firmware does; pvg_g474_calibration_ccm (PVG_HOT_CODE_IN_CCM) from CCM SRAM, copied there
// first (board/src/ccm_hot_code.ld.in). Their figures side by side settle the placement.
#include <cstdint>

#include "pvg/cortexm/console.hpp"
#include "pvg/stm32g4/board_hal.hpp"
#include "pvg/stm32g4/clock_tree.hpp"
#include "test_content.hpp"

extern "C" void pvg_fdcan1_it0_handler() {}

#if PVG_HOT_CODE_IN_CCM
extern "C" std::uint32_t __ccm_text_start[], __ccm_text_end[], __ccm_text_load[];
namespace {
// The hot code's load image from flash into CCM, before anything calls it.
std::uint32_t copy_hot_code() noexcept {
  std::uint32_t* to = __ccm_text_start;
  const std::uint32_t* from = __ccm_text_load;
  while (to < __ccm_text_end) *to++ = *from++;
  asm volatile("dsb\n\tisb" ::: "memory");  // the copied instructions before the first fetch
  return static_cast<std::uint32_t>(reinterpret_cast<std::uintptr_t>(__ccm_text_end) -
                                    reinterpret_cast<std::uintptr_t>(__ccm_text_start));
}
}  // namespace
#endif

namespace {
using Engine = pvg::image_test::Engine;
Engine g_engine;
// Called through a pointer, so that the compiler keeps the tick as one out-of-line
// function (no clone specialised for this call site), as in the firmware and the QEMU
// images (tools/compare-tick.sh compares the firmware's with the QEMU app image's).
using TickFn = const Engine::Output& (Engine::*)(const Engine::JointVector&, const Engine::JointVector&) noexcept;
TickFn volatile g_tick = &Engine::tick;
}  // namespace

int main() {
  using namespace pvg;
  const stm32g4::ClockSource source = stm32g4::configure_clock_tree();
  stm32g4::configure_peripherals();
  auto& out = cortexm::console();
  out.text("pvg calibration on NUCLEO-G474RE: ").text(stm32g4::to_string(source)).endl();
#if PVG_HOT_CODE_IN_CCM
  out.text("placement: tick hot code in CCM SRAM (").udec(copy_hot_code()).text(" bytes)").endl();
#else
  out.text("placement: tick from flash through the ART cache").endl();
#endif
  constexpr int kTicks = 2000;
  for (const fwdata::Scenario* sc : fwdata::kScenarios) {
    if (image_test::configure_engine(g_engine, *sc->content) != Status::ok) {
      out.text(sc->name).text(": the engine refused the content").endl();
      continue;
    }
    std::uint32_t worst = 0;
    std::uint64_t total = 0;
    for (int k = 0; k < kTicks; ++k) {
      const fwdata::Input& in = sc->inputs[k % sc->step_count];
      image_test::prepare_step(g_engine, in, k < sc->step_count);
      const auto q = image_test::joint_positions(in);
      const auto qd = image_test::joint_velocities(in);
      asm volatile("" ::"r"(&q), "r"(&qd) : "memory");
      const std::uint32_t t0 = stm32g4::cycle_count();
      (void)(g_engine.*g_tick)(q, qd);
      const std::uint32_t cycles = stm32g4::cycle_count() - t0;
      total += cycles;
      if (cycles > worst) worst = cycles;
    }
    out.text(sc->name).text(": ").dec(kTicks).text(" ticks, worst ").udec(worst).text(" cycles = ")
        .udec(worst * 100u / 17u).text(" ns at 170 MHz, mean ").udec(static_cast<std::uint32_t>(total / kTicks))
        .text(" cycles").endl();
  }
  out.text("calibration done: please report these lines (docs/timing.md)").endl();
  for (;;) {
  }
}
