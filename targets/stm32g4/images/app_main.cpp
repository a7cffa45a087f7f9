// The controller firmware for the NUCLEO-G474RE: the same ControllerApp the host target
// and the QEMU boards run (float core, the M4F's scalar), on the part's peripherals:
// FDCAN1 at 1 Mbit/s nominal and 5 Mbit/s data to seven CiA 402 drives (standard profile),
// guides booted from the A/B slots in flash bank 2, the IWDG, TIM2's microsecond clock,
// and a log on the ST-LINK virtual COM port. The first lines it prints (115 200 8N1):
//   pvg 0.1.0 on NUCLEO-G474RE (STM32G474RE, Cortex-M4F 170 MHz)
//   clock: HSE 24 MHz crystal, PLL 170 MHz
//   can: kernel clock 170 MHz, delay compensation on
//   reset: power-on | watchdog | software
//   info: ... the app's boot result (image slot, sequence) and state changes
#include <cstdint>

#include "pvg/app/controller_app.hpp"
#include "pvg/app/image_boot.hpp"
#include "pvg/app/image_rules.hpp"
#include "pvg/cortexm/console.hpp"
#include "pvg/stm32g4/board_hal.hpp"
#include "pvg/stm32g4/clock_tree.hpp"
#include "pvg/stm32g4/g4_flash.hpp"
#include "pvg/stm32g4/mmio_flash_bus.hpp"

namespace {

using namespace pvg;
using App = app::ControllerApp<float>;
using Port = stm32g4::fdcan::FdcanPort<stm32g4::Fdcan1Bus, 64>;

constexpr std::uint32_t kNominalBps = 1'000'000, kDataBps = 5'000'000;

stm32g4::Fdcan1Bus g_can_bus;
Port g_port(g_can_bus);
stm32g4::MmioFlashBus g_flash_bus;
stm32g4::G4Flash<stm32g4::MmioFlashBus> g_flash(g_flash_bus);
stm32g4::Tim2Clock g_clock;
stm32g4::IwdgWatchdog g_watchdog;
stm32g4::UsartLog g_log;
app::ImageBoot<float> g_boot(g_flash, image::split_in_halves(stm32g4::kBank2Geometry));

App::Config board_config() noexcept {
  App::Config c = app::default_board<float, config::kMaxDof>(7);
  c.rates = {kNominalBps, kDataBps};
  return c;
}

App g_app(app::AppHal{g_port, g_clock, g_watchdog, g_log}, board_config(), g_boot);

// The kernel clock for these rates (fdcan_bit_timing.hpp): the PLL's 170 MHz for 1/5 Mbit/s,
// the crystal's 24 MHz where only it gives the data phase delay compensation (2 Mbit/s);
// never the crystal when the board runs on HSI16.
stm32g4::fdcan::KernelChoice kernel_clock(stm32g4::ClockSource source) noexcept {
  return stm32g4::fdcan::choose_kernel_clock(stm32g4::kFdcanKernelHz,
                                             source == stm32g4::ClockSource::hse ? stm32g4::kHseHz : 0u, kNominalBps,
                                             800, kDataBps, 750);
}

stm32g4::fdcan::Config can_config(const stm32g4::fdcan::KernelChoice& kernel) noexcept {
  stm32g4::fdcan::Config c;
  c.timing = kernel.timing;
  c.standard[0] = {stm32g4::fdcan::FilterType::range, stm32g4::fdcan::FilterAction::fifo0, 0x000, 0x7FF};
  c.standard_count = 1;  // every standard ID into FIFO 0; the app sorts them (extended IDs rejected)
  return c;
}

const char* reset_cause(std::uint32_t csr) noexcept {
  if ((csr & stm32g4::rcc::kIwdgResetFlag) != 0) return "watchdog";
  if ((csr & stm32g4::rcc::kSoftwareResetFlag) != 0) return "software";
  return "power-on or pin";
}

}  // namespace

extern "C" void pvg_fdcan1_it0_handler() { g_port.on_interrupt(); }

int main() {
  const stm32g4::ClockSource source = stm32g4::configure_clock_tree();
  stm32g4::configure_peripherals();
  const std::uint32_t csr = stm32g4::mmio(stm32g4::rcc::kCsr);
  stm32g4::mmio(stm32g4::rcc::kCsr) = csr | stm32g4::rcc::kRemoveResetFlags;
  auto& out = cortexm::console();
  out.text("pvg ").text(PVG_VERSION).text(" on NUCLEO-G474RE (STM32G474RE, Cortex-M4F 170 MHz)").endl();
  out.text("clock: ").text(stm32g4::to_string(source)).endl();
  out.text("reset: ").text(reset_cause(csr)).endl();
  // The slots are bank 2 of a dual-bank flash: in single-bank mode those addresses are
  // other pages of the one bank (and erasing them would stall the tick). Refuse to run.
  if ((stm32g4::mmio(stm32g4::flash::kOptr) & stm32g4::flash::kDualBank) == 0) {
    out.text("flash is in single-bank mode (FLASH_OPTR.DBANK = 0): set DBANK with STM32CubeProgrammer "
             "(-ob DBANK=1) and reflash; the app does not start").endl();
    for (;;) {
    }
  }
  const stm32g4::fdcan::KernelChoice kernel = kernel_clock(source);
  if (kernel.clock == stm32g4::fdcan::KernelClock::hse) {
    stm32g4::mmio(stm32g4::rcc::kCcipr) =
        (stm32g4::mmio(stm32g4::rcc::kCcipr) & ~stm32g4::rcc::kFdcanSelMask) | stm32g4::rcc::kFdcanSelHse;
  }
  out.text("can: kernel clock ").udec(kernel.hz / 1'000'000u).text(" MHz, delay compensation ")
      .text(kernel.timing.delay_compensation ? "on" : "off").endl();
  if (const auto e = g_port.configure(can_config(kernel)); e != stm32g4::fdcan::ConfigureError::ok) {
    out.text("FDCAN1 configuration failed: code ").udec(static_cast<std::uint32_t>(e)).endl();
  }
  stm32g4::mmio(stm32g4::scb::kNvicIser0) = 1u << stm32g4::kIrqFdcan1It0;
  for (;;) {
    g_app.poll();
    g_log.drain();
  }
}
