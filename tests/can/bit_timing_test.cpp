// Worst-case frame lengths and durations against values computed by hand from the
// ISO 11898-1 frame layout (the arithmetic is written next to each number).
#include <gtest/gtest.h>

#include "pvg/can/bit_timing.hpp"
#include "pvg/can/busload.hpp"

namespace pvg::can {
namespace {

TEST(BitTiming, ClassicStandardFrames) {
  // 47 + 8n fixed bits + ⌊(34 + 8n − 1)/4⌋ stuff bits.
  EXPECT_EQ(worst_case_frame_bits(false, false, false, 0).nominal, 47u + 8u);    // ⌊33/4⌋ = 8
  EXPECT_EQ(worst_case_frame_bits(false, false, false, 1).nominal, 55u + 10u);   // ⌊41/4⌋ = 10
  EXPECT_EQ(worst_case_frame_bits(false, false, false, 6).nominal, 95u + 20u);   // ⌊81/4⌋ = 20
  EXPECT_EQ(worst_case_frame_bits(false, false, false, 8).nominal, 111u + 24u);  // ⌊97/4⌋ = 24 → 135
  EXPECT_EQ(worst_case_frame_bits(false, false, false, 8).data, 0u);
  // At 1 Mbit/s, 135 bits = 135 µs; at 500 kbit/s 270 µs.
  EXPECT_EQ(worst_case_duration_ns(classic_frame(0x123, 8), {1'000'000, 1'000'000}), 135'000u);
  EXPECT_EQ(worst_case_duration_ns(classic_frame(0x123, 8), {500'000, 500'000}), 270'000u);
}

TEST(BitTiming, ClassicExtendedFrame) {
  // 67 + 8n fixed bits (20 more id/control bits) + ⌊(54 + 8n − 1)/4⌋: 8 bytes 131 + 29 = 160.
  EXPECT_EQ(worst_case_frame_bits(false, false, true, 8).nominal, 160u);
}

TEST(BitTiming, FdStandardFramesWithBitRateSwitch) {
  // 12 bytes: nominal 17 + 4 stuff + 12 (ACK 2, EOF 7, IFS 3) = 33;
  // data 1 ESI + 4 DLC + 96 + (⌊117/4⌋ − 4 = 25) + 4 SC + 17 CRC + 6 fixed + 1 delim = 154.
  FrameBits b = worst_case_frame_bits(true, true, false, 12);
  EXPECT_EQ(b.nominal, 33u);
  EXPECT_EQ(b.data, 154u);
  // 1 Mbit/s + 5 Mbit/s: 33 µs + 30.8 µs.
  EXPECT_EQ(duration_ns(b, {1'000'000, 5'000'000}), 63'800u);
  // 32 bytes (CRC21): data 5 + 256 + (⌊277/4⌋ − 4 = 65) + 4 + 21 + 7 + 1 = 359 → 33 µs + 71.8 µs.
  b = worst_case_frame_bits(true, true, false, 32);
  EXPECT_EQ(b.data, 359u);
  EXPECT_EQ(duration_ns(b, {1'000'000, 5'000'000}), 104'800u);
  // 64 bytes: data 5 + 512 + (⌊533/4⌋ − 4 = 129) + 33 = 679; at 500 k / 2 M: 66 µs + 339.5 µs.
  b = worst_case_frame_bits(true, true, false, 64);
  EXPECT_EQ(b.data, 679u);
  EXPECT_EQ(duration_ns(b, {500'000, 2'000'000}), 405'500u);
  // 8 bytes: data 5 + 64 + (⌊85/4⌋ − 4 = 17) + 4 + 17 + 6 + 1 = 114.
  EXPECT_EQ(worst_case_frame_bits(true, true, false, 8).data, 114u);
}

TEST(BitTiming, FdWithoutBitRateSwitchIsAllNominal) {
  const FrameBits b = worst_case_frame_bits(true, false, false, 8);
  EXPECT_EQ(b.nominal, 33u + 114u);
  EXPECT_EQ(b.data, 0u);
}

TEST(BusLoad, FdSevenJointsAt1kHzFitsBelow70Percent) {
  BusLoadConfig c;  // 7 drives, 1 kHz, FD 1 M / 5 M, telemetry 50 Hz with 8 guides
  const BusLoad b = compute_bus_load(c);
  ASSERT_TRUE(b.valid);
  // Per second [ns]: SYNC 65 000 × 1000; command 104 800 × 1000; feedback 63 800 × 7000;
  // status+force 55 800 × 100; guides 53 800 × 400; heartbeats 65 000 × 70; reserve 135 000 × 20.
  const std::uint64_t want = 65'000'000ull + 104'800'000ull + 446'600'000ull + 5'580'000ull + 21'520'000ull +
                             4'550'000ull + 2'700'000ull;
  EXPECT_EQ(b.busy_ns_per_s, want);
  EXPECT_EQ(b.load_ppm, 650'750u);
  EXPECT_EQ(b.blocking_ns, 135'000u);
  EXPECT_EQ(b.feedback_ns, 135'000u + 65'000u + 446'600u);
  EXPECT_EQ(b.cycle_exchange_ns, 646'600u + 104'800u + 135'000u);
  EXPECT_EQ(check_bus_load(b), BusLoadCheck::ok);
}

TEST(BusLoad, ClassicSevenJointsAt1kHzIsRefused) {
  BusLoadConfig c;
  c.profile = BusProfile::classic;
  c.rates = {1'000'000, 1'000'000};
  const BusLoad b = compute_bus_load(c);
  ASSERT_TRUE(b.valid);
  // Cyclic alone: 65 + 7 × (115 + 135 + 115) = 2620 µs per 1 ms cycle.
  EXPECT_GT(b.load_ppm, 2'600'000u);
  EXPECT_EQ(check_bus_load(b), BusLoadCheck::over_limit);
  // At 250 Hz with two guides in telemetry it fits.
  c.rate_hz = 250;
  c.guides = 2;
  const BusLoad slow = compute_bus_load(c);
  EXPECT_LT(slow.load_ppm, kMaxBusLoadPpm);
  EXPECT_EQ(check_bus_load(slow), BusLoadCheck::ok);
}

TEST(BusLoad, BadConfigurationsAreRefused) {
  BusLoadConfig c;
  c.drives = 16;
  EXPECT_EQ(check_bus_load(compute_bus_load(c)), BusLoadCheck::bad_configuration);
  c.drives = 7;
  c.rates.data_bps = 500'000;  // data phase slower than nominal
  EXPECT_EQ(check_bus_load(compute_bus_load(c)), BusLoadCheck::bad_configuration);
}

}  // namespace
}  // namespace pvg::can
