// The FDCAN bit-timing calculation against hand-computed cases and, over a sweep of
// kernel clocks and bit rates, against RM0440's register ranges and the exact-rate rule.
#include <gtest/gtest.h>

#include <cstdlib>

#include "pvg/stm32g4/fdcan_bit_timing.hpp"

namespace pvg::stm32g4::fdcan {
namespace {

TEST(FdcanBitTiming, At170MHz1And5MbitSAreExactWithDelayCompensation) {
  constexpr BitTiming t = bit_timing(170'000'000, 1'000'000, 800, 5'000'000, 750);
  static_assert(t.error == TimingError::ok);
  // Nominal: 170 tq of one kernel clock; tseg2 = 20 % of 170 = 34, tseg1 = 135, sjw 34.
  EXPECT_EQ(t.nominal.prescaler, 1u);
  EXPECT_EQ(t.nominal.tseg1, 135u);
  EXPECT_EQ(t.nominal.tseg2, 34u);
  EXPECT_EQ(t.nbtp(), (33u << 25) | (0u << 16) | (134u << 8) | 33u);
  EXPECT_EQ(t.nbtp(), 0x4200'8621u);
  // Data: 34 tq; tseg2 = 25 % of 34 = 8.5 → 9, tseg1 = 24; TDC offset 1 · (1 + 24) = 25.
  EXPECT_EQ(t.data.tseg1, 24u);
  EXPECT_EQ(t.data.tseg2, 9u);
  EXPECT_TRUE(t.delay_compensation);
  EXPECT_EQ(t.tdc_offset_mtq, 25u);
  EXPECT_EQ(t.dbtp(), 0x0080'1788u);  // TDC | DTSEG1 23 | DTSEG2 8 | DSJW 8
  EXPECT_EQ(t.tdcr(), 25u << 8);
}

TEST(FdcanBitTiming, At170MHz2MbitSNeedsPrescaler5AndRunsWithoutDelayCompensation) {
  const BitTiming t = bit_timing(170'000'000, 1'000'000, 800, 2'000'000, 750);
  ASSERT_EQ(t.error, TimingError::ok);
  EXPECT_EQ(t.data.prescaler, 5u);  // 85 tq do not fit 1 + 32 + 16; 170/4 and 170/6 MHz are not whole
  EXPECT_EQ(t.data.quanta(), 17u);
  EXPECT_EQ(t.data.tseg2, 4u);      // 4.25 → 4
  EXPECT_FALSE(t.delay_compensation);
  EXPECT_EQ(t.dbtp() & (1u << 23), 0u);
}

// The board's choice of kernel clock (170 MHz PLL Q or the 24 MHz crystal).
TEST(FdcanKernelClock, ThePllFor5MbitSTheCrystalFor2MbitSSoThatBothHaveDelayCompensation) {
  const KernelChoice five = choose_kernel_clock(170'000'000, 24'000'000, 1'000'000, 800, 5'000'000, 750);
  EXPECT_EQ(five.clock, KernelClock::pllq);
  EXPECT_TRUE(five.timing.delay_compensation);
  EXPECT_EQ(five.timing.dbtp(), 0x00801788u);  // as at 170 MHz above
  const KernelChoice two = choose_kernel_clock(170'000'000, 24'000'000, 1'000'000, 800, 2'000'000, 750);
  EXPECT_EQ(two.clock, KernelClock::hse);
  EXPECT_EQ(two.hz, 24'000'000u);
  ASSERT_EQ(two.timing.error, TimingError::ok);
  EXPECT_TRUE(two.timing.delay_compensation);
  // 24 MHz / 2 Mbit/s = 12 tq at prescaler 1: 1 + 8 + 3 (75 %); TDCO = 1 · (1 + 8) = 9.
  EXPECT_EQ(two.timing.data.prescaler, 1u);
  EXPECT_EQ(1 + two.timing.data.tseg1 + two.timing.data.tseg2, 12u);
  EXPECT_EQ(two.timing.data.tseg1, 8u);
  EXPECT_EQ(two.timing.tdc_offset_mtq, 9u);
  // 1 Mbit/s nominal from 24 MHz: 24 tq, 80 % → 1 + 18 + 5.
  EXPECT_EQ(1 + two.timing.nominal.tseg1 + two.timing.nominal.tseg2, 24u);
  EXPECT_EQ(two.timing.nominal.tseg2, 5u);
}

TEST(FdcanKernelClock, WithoutTheCrystalTheBoardStaysOnThePllWithoutDelayCompensation) {
  const KernelChoice two = choose_kernel_clock(170'000'000, 0, 1'000'000, 800, 2'000'000, 750);
  EXPECT_EQ(two.clock, KernelClock::pllq);
  EXPECT_EQ(two.timing.error, TimingError::ok);
  EXPECT_FALSE(two.timing.delay_compensation);
  // Classic CAN needs no data phase: the PLL.
  EXPECT_EQ(choose_kernel_clock(170'000'000, 24'000'000, 500'000, 875, 0, 0).clock, KernelClock::pllq);
  // 3 Mbit/s: 8 tq from the crystal, with compensation; 7 Mbit/s: from neither (the PLL's error).
  EXPECT_EQ(choose_kernel_clock(170'000'000, 24'000'000, 1'000'000, 800, 3'000'000, 750).clock, KernelClock::hse);
  const KernelChoice seven = choose_kernel_clock(170'000'000, 24'000'000, 1'000'000, 800, 7'000'000, 750);
  EXPECT_EQ(seven.clock, KernelClock::pllq);
  EXPECT_NE(seven.timing.error, TimingError::ok);
}

TEST(FdcanBitTiming, At80MHzEveryPvgRateHasDelayCompensation) {
  for (std::uint32_t rate : {2'000'000u, 5'000'000u}) {
    const BitTiming t = bit_timing(80'000'000, 1'000'000, 800, rate, 750);
    ASSERT_EQ(t.error, TimingError::ok);
    EXPECT_EQ(t.data.prescaler, 1u);
    EXPECT_TRUE(t.delay_compensation);
  }
}

TEST(FdcanBitTiming, RatesThatNoSplitGivesExactlyAreRefused) {
  EXPECT_EQ(bit_timing(24'000'000, 1'000'000, 800, 5'000'000, 750).error, TimingError::no_exact_timing);
  EXPECT_EQ(bit_timing(170'000'000, 0, 800, 0, 750).error, TimingError::zero_rate);
  EXPECT_EQ(bit_timing(170'000'000, 1'000'000, 950, 0, 750).error, TimingError::bad_sample_point);
}

TEST(FdcanBitTiming, EverySolutionOfASweepIsExactInRangeAndNearTheSamplePoint) {
  int solved = 0;
  for (std::uint32_t mhz : {16u, 20u, 40u, 48u, 60u, 64u, 80u, 85u, 120u, 160u, 170u}) {
    for (std::uint32_t rate : {125'000u, 250'000u, 500'000u, 1'000'000u, 2'000'000u, 4'000'000u, 5'000'000u, 8'000'000u}) {
      for (const Limits* limits : {&kNominalLimits, &kDataLimits}) {
        const SegmentsResult r = segments_for(mhz * 1'000'000, rate, 800, *limits);
        if (r.error != TimingError::ok) continue;
        ++solved;
        const Segments& s = r.segments;
        EXPECT_EQ(std::uint64_t{s.prescaler} * s.quanta() * rate, std::uint64_t{mhz} * 1'000'000);
        EXPECT_LE(s.prescaler, limits->max_prescaler);
        EXPECT_GE(s.tseg1, limits->min_tseg1);
        EXPECT_LE(s.tseg1, limits->max_tseg1);
        EXPECT_GE(s.tseg2, limits->min_tseg2);
        EXPECT_LE(s.tseg2, limits->max_tseg2);
        EXPECT_LE(s.sjw, s.tseg2);
        // Within one time quantum of 80 %.
        EXPECT_LE(std::abs(static_cast<int>(s.sample_point_permille()) - 800), static_cast<int>(1000 / s.quanta() + 1))
            << mhz << " MHz, " << rate << " bit/s";
      }
    }
  }
  EXPECT_GT(solved, 100);
}

}  // namespace
}  // namespace pvg::stm32g4::fdcan
