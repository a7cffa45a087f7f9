// Nominal and data bit timing of the FDCAN from its kernel clock (RM0440 44.3.2 "bit
// timing" and the NBTP/DBTP/TDCR registers, 44.4.3/44.4.8/44.4.15), as pure constexpr
// functions: the board computes its register values at compile time and the host tests
// check them against the manual's ranges and hand-computed cases.
//
// A bit is 1 + tseg1 + tseg2 time quanta of prescaler kernel clocks (the sync segment,
// then propagation + phase 1 before the sample point, phase 2 after it). The fields hold
// each value minus one. Ranges:
//   nominal  prescaler 1..512, tseg1 2..256, tseg2 1..128 (NTSEG2 ≥ 0), sjw 1..128
//   data     prescaler 1..32,  tseg1 1..32,  tseg2 1..16,  sjw 1..16
// Rules kept (ISO 11898-1 and CiA 601-3's recommendations for CAN FD):
//   - the bit rate is exact: kernel clock = prescaler · tq per bit · bit rate;
//   - the smallest prescaler that fits (the most time quanta: the finest sample point);
//   - sjw = tseg2 (as large as the phase segment after the sample point allows);
//   - the sample point is the one asked for to the nearest time quantum;
//   - transmitter delay compensation in the data phase (TDC) needs a data prescaler of
//     1 or 2 (44.3.2: "TDC ... DBRP = 0 or 1"); its offset TDCO is the sample point in
//     kernel clocks, prescaler · (1 + tseg1), which must fit TDCO's 7 bits. At a data
//     prescaler above 2 TDC is left off (at 2 Mbit/s and below the transceiver loop
//     delay, ~0.2 µs, stays well inside the sample point).
#pragma once

#include <cstdint>

#include "pvg/stm32g4/fdcan_registers.hpp"

namespace pvg::stm32g4::fdcan {

enum class TimingError : std::uint8_t {
  ok = 0,
  zero_rate,         // a bit rate or the kernel clock is 0
  bad_sample_point,  // outside 50.0..90.0 %
  no_exact_timing,   // no prescaler and segment split gives this bit rate exactly
};

struct Segments {
  std::uint32_t prescaler = 1;  // kernel clocks per time quantum
  std::uint32_t tseg1 = 0;      // time quanta before the sample point (after the sync segment)
  std::uint32_t tseg2 = 0;      // time quanta after it
  std::uint32_t sjw = 0;        // resynchronisation jump width [tq]
  constexpr std::uint32_t quanta() const noexcept { return 1 + tseg1 + tseg2; }
  // Sample point [per mille of the bit].
  constexpr std::uint32_t sample_point_permille() const noexcept { return 1000 * (1 + tseg1) / quanta(); }
};

struct Limits {
  std::uint32_t max_prescaler, min_tseg1, max_tseg1, min_tseg2, max_tseg2, max_sjw;
};
inline constexpr Limits kNominalLimits{512, 2, 256, 1, 128, 128};
inline constexpr Limits kDataLimits{32, 1, 32, 1, 16, 16};

struct SegmentsResult {
  TimingError error = TimingError::ok;
  Segments segments{};
};

constexpr SegmentsResult segments_for(std::uint32_t kernel_hz, std::uint32_t bit_rate, std::uint32_t sample_point_permille,
                                      const Limits& limits) noexcept {
  if (kernel_hz == 0 || bit_rate == 0) return {TimingError::zero_rate, {}};
  if (sample_point_permille < 500 || sample_point_permille > 900) return {TimingError::bad_sample_point, {}};
  for (std::uint32_t p = 1; p <= limits.max_prescaler; ++p) {
    const std::uint64_t per_bit = std::uint64_t{p} * bit_rate;
    if (kernel_hz % per_bit != 0) continue;
    const auto quanta = static_cast<std::uint32_t>(kernel_hz / per_bit);
    // tseg2 to the nearest quantum of (1 − sample point) · quanta.
    const std::uint32_t tseg2 = (quanta * (1000 - sample_point_permille) + 500) / 1000;
    if (quanta < 1 + limits.min_tseg1 + limits.min_tseg2 || tseg2 < limits.min_tseg2) continue;
    const std::uint32_t tseg1 = quanta - 1 - tseg2;
    if (tseg1 < limits.min_tseg1 || tseg1 > limits.max_tseg1 || tseg2 > limits.max_tseg2) continue;
    return {TimingError::ok, {p, tseg1, tseg2, tseg2 < limits.max_sjw ? tseg2 : limits.max_sjw}};
  }
  return {TimingError::no_exact_timing, {}};
}

struct BitTiming {
  TimingError error = TimingError::ok;
  Segments nominal{};
  Segments data{};
  bool delay_compensation = false;    // TDC on
  std::uint32_t tdc_offset_mtq = 0;   // TDCO [kernel clocks]
  // Register values.
  constexpr std::uint32_t nbtp() const noexcept {
    return field(nominal.sjw - 1, 25, 7) | field(nominal.prescaler - 1, 16, 9) | field(nominal.tseg1 - 1, 8, 8) |
           field(nominal.tseg2 - 1, 0, 7);
  }
  constexpr std::uint32_t dbtp() const noexcept {
    return (delay_compensation ? 1u << 23 : 0u) | field(data.prescaler - 1, 16, 5) | field(data.tseg1 - 1, 8, 5) |
           field(data.tseg2 - 1, 4, 4) | field(data.sjw - 1, 0, 4);
  }
  constexpr std::uint32_t tdcr() const noexcept { return field(tdc_offset_mtq, 8, 7); }  // TDCF 0: no filter window
};

inline constexpr std::uint32_t kMaxTdcOffset = 127;

// Both phases. `data_rate` = 0: classic CAN (the data phase mirrors the nominal one,
// register values within the data ranges are not needed and DBTP keeps its reset value).
constexpr BitTiming bit_timing(std::uint32_t kernel_hz, std::uint32_t nominal_rate, std::uint32_t nominal_sp_permille,
                               std::uint32_t data_rate, std::uint32_t data_sp_permille) noexcept {
  BitTiming t;
  const SegmentsResult n = segments_for(kernel_hz, nominal_rate, nominal_sp_permille, kNominalLimits);
  if (n.error != TimingError::ok) return {n.error, {}, {}, false, 0};
  t.nominal = n.segments;
  if (data_rate == 0) {
    t.data = {1, 11, 4, 4};  // DBTP's reset value 0x00000A33: unused without FD
    return t;
  }
  const SegmentsResult d = segments_for(kernel_hz, data_rate, data_sp_permille, kDataLimits);
  if (d.error != TimingError::ok) return {d.error, {}, {}, false, 0};
  t.data = d.segments;
  const std::uint32_t offset = t.data.prescaler * (1 + t.data.tseg1);
  t.delay_compensation = t.data.prescaler <= 2 && offset <= kMaxTdcOffset;
  t.tdc_offset_mtq = t.delay_compensation ? offset : 0;
  return t;
}

// Which kernel clock FDCAN runs from (RCC CCIPR.FDCANSEL, RM0440 7.4.26): the HSE crystal
// itself (0) or the PLL's Q output (1). The rates the board wants do not all come exactly
// with a data prescaler of 1 or 2 from one clock — at 170 MHz, 2 Mbit/s needs prescaler 5
// and so runs without transmitter delay compensation — so the board picks per rate.
enum class KernelClock : std::uint8_t { hse = 0, pllq = 1 };

struct KernelChoice {
  KernelClock clock = KernelClock::pllq;
  std::uint32_t hz = 0;
  BitTiming timing{};
};

// The PLL's clock when its timing is exact and, for FD, has delay compensation; else the
// crystal's if that is (hse_hz = 0: no crystal, as when the board fell back to HSI16);
// else whichever is exact, the PLL first (finer time quanta); else the PLL's error.
constexpr KernelChoice choose_kernel_clock(std::uint32_t pll_hz, std::uint32_t hse_hz, std::uint32_t nominal_rate,
                                           std::uint32_t nominal_sp_permille, std::uint32_t data_rate,
                                           std::uint32_t data_sp_permille) noexcept {
  const KernelChoice pll{KernelClock::pllq, pll_hz,
                         bit_timing(pll_hz, nominal_rate, nominal_sp_permille, data_rate, data_sp_permille)};
  const auto good = [data_rate](const BitTiming& t) {
    return t.error == TimingError::ok && (data_rate == 0 || t.delay_compensation);
  };
  if (good(pll.timing)) return pll;
  if (hse_hz != 0) {
    const KernelChoice hse{KernelClock::hse, hse_hz,
                           bit_timing(hse_hz, nominal_rate, nominal_sp_permille, data_rate, data_sp_permille)};
    if (good(hse.timing) || (pll.timing.error != TimingError::ok && hse.timing.error == TimingError::ok)) return hse;
  }
  return pll;
}

}  // namespace pvg::stm32g4::fdcan
