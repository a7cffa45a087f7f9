// Silicon calibration for whoever has a NUCLEO-G474RE: every tick scenario of the QEMU
// M4F board's timing image (the same pvg-fwdata content and joint states, the float core)
// timed with the DWT cycle counter at 170 MHz and printed over the ST-LINK virtual COM
// port (115 200 8N1). docs/timing.md ("NUCLEO-G474RE") says how to run it and what to report.
#include <cstdint>

#include "pvg/cortexm/console.hpp"
#include "pvg/stm32g4/board_hal.hpp"
#include "pvg/stm32g4/clock_tree.hpp"
#include "test_content.hpp"

extern "C" void pvg_fdcan1_it0_handler() {}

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
