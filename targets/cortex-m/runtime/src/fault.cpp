// Fault reporting: every fault and unexpected exception ends here (through
// pvg_fault_entry in startup.S, already on the fault stack), is described over
// the board's text output (board_io.hpp) with the registers the core stacked, and exits with kExitFault.
#include <cstdint>

#include "pvg/cortexm/console.hpp"
#include "pvg/cortexm/registers.hpp"
#include "pvg/cortexm/runtime.hpp"
#include "pvg/cortexm/board_io.hpp"

extern "C" [[noreturn]] void pvg_fault_report(const std::uint32_t* frame, std::uint32_t exc_return) noexcept;
extern "C" std::uint32_t __main_stack_limit[], __ram_start[], __ram_end[];  // linker script

namespace pvg::cortexm {
namespace {

constexpr std::uint32_t kFrameBytes = 8 * 4;  // r0-r3, r12, lr, pc, xPSR

const char* exception_name(std::uint32_t number) noexcept {
  switch (number) {
    case 2: return "NMI";
    case 3: return "HardFault";
    case 4: return "MemManage";
    case 5: return "BusFault";
    case 6: return "UsageFault";
    case 11: return "SVCall";
    case 12: return "DebugMonitor";
    case 14: return "PendSV";
    case 15: return "SysTick";
    default: return number >= 16 ? "IRQ" : "reserved";
  }
}

// The CFSR/HFSR bits a reader most often needs, by their Armv7-M names.
void describe_status(Console& out, std::uint32_t cfsr, std::uint32_t hfsr) noexcept {
  struct Bit {
    std::uint32_t mask;
    const char* name;
  };
  static constexpr Bit kCfsrBits[] = {
      {1u << 0, "IACCVIOL"},  {1u << 1, "DACCVIOL"},   {1u << 3, "MUNSTKERR"}, {1u << 4, "MSTKERR"},
      {1u << 5, "MLSPERR"},   {1u << 8, "IBUSERR"},    {1u << 9, "PRECISERR"}, {1u << 10, "IMPRECISERR"},
      {1u << 11, "UNSTKERR"}, {1u << 12, "STKERR"},    {1u << 13, "LSPERR"},   {1u << 16, "UNDEFINSTR"},
      {1u << 17, "INVSTATE"}, {1u << 18, "INVPC"},     {1u << 19, "NOCP"},     {1u << 24, "UNALIGNED"},
      {1u << 25, "DIVBYZERO"},
  };
  out.text("  CFSR=").hex(cfsr).text(" HFSR=").hex(hfsr).text(" :");
  for (const Bit& b : kCfsrBits) {
    if ((cfsr & b.mask) != 0) out.text(" ").text(b.name);
  }
  if ((hfsr & (1u << 30)) != 0) out.text(" FORCED");
  if ((hfsr & (1u << 1)) != 0) out.text(" VECTTBL");
  out.endl();
}

}  // namespace

void fatal(const char* what, const char* file, int line) noexcept {
  Console& out = console();
  out.flush();
  out.text("FATAL: ").text(what).text(" at ").text(file).text(":").dec(line).endl();
  board_exit(kExitFault);
}

}  // namespace pvg::cortexm

extern "C" void pvg_fault_report(const std::uint32_t* frame, std::uint32_t exc_return) noexcept {
  using namespace pvg::cortexm;
  std::uint32_t ipsr;
  asm volatile("mrs %0, ipsr" : "=r"(ipsr));
  const std::uint32_t number = ipsr & 0x1FF;
  const std::uint32_t cfsr = reg(scb::kCfsr);
  const std::uint32_t hfsr = reg(scb::kHfsr);

  Console& out = console();
  out.flush();
  out.text("FAULT: ").text(exception_name(number)).text(" (exception ").udec(number);
  if (number >= 16) out.text(", IRQ ").udec(number - 16);
  out.text(") EXC_RETURN=").hex(exc_return).endl();
  describe_status(out, cfsr, hfsr);
  if ((cfsr & scb::kCfsrMmfarValid) != 0) out.text("  MMFAR=").hex(reg(scb::kMmfar)).endl();
  if ((cfsr & scb::kCfsrBfarValid) != 0) out.text("  BFAR=").hex(reg(scb::kBfar)).endl();

  const auto at = reinterpret_cast<std::uint32_t>(frame);
  const bool stacking_failed = (cfsr & (scb::kCfsrMemStackingError | scb::kCfsrBusStackingError)) != 0;
  const auto ram_start = reinterpret_cast<std::uint32_t>(__ram_start);
  const auto ram_end = reinterpret_cast<std::uint32_t>(__ram_end);
  if (stacking_failed || at < ram_start || at > ram_end - kFrameBytes) {
    out.text("  no exception frame (SP=").hex(at).text(")");
    if (at < reinterpret_cast<std::uint32_t>(__main_stack_limit)) out.text(": main stack overflow");
    out.endl();
  } else {
    static constexpr const char* kNames[] = {"r0", "r1", "r2", "r3", "r12", "lr", "pc", "xpsr"};
    out.text(" ");
    for (int i = 0; i < 8; ++i) out.text(" ").text(kNames[i]).text("=").hex(frame[i]);
    out.endl();
  }
  board_exit(kExitFault);
}
