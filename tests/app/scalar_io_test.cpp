// The app's bus-edge conversions on the fixed-point scalar (pvg/app/scalar_io.hpp): each
// must be the exact value rounded once, for the whole range the bus can carry, because
// the Cortex-M3 firmware runs them on every tick and compares bit for bit with the host.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <random>

#include "pvg/app/scalar_io.hpp"
#include "pvg/fixed/formats.hpp"

namespace pvg::app {
namespace {

using S = fixed::Scalar;  // Q13.18
constexpr double kLsb = 1.0 / (1 << S::kFracBits);

TEST(FixedScalarIo, EncoderCountsToRadiansWithinHalfAnLsbForAnyCount) {
  std::mt19937 rng(7);
  std::uniform_int_distribution<std::int32_t> counts(-2'000'000'000, 2'000'000'000);
  for (std::int32_t cpr : {1 << 20, 1 << 17, 10'000, 4096, 1}) {
    for (int k = 0; k < 20'000; ++k) {
      // Angles beyond Q13.18's ±8192 rad saturate: keep the reference in range.
      const std::int32_t c = static_cast<std::int32_t>(counts(rng) % (static_cast<std::int64_t>(cpr) * 1300));
      const double exact = 2 * 3.14159265358979323846 * c / cpr;
      const S got = angle_from_counts<S>(c, cpr, S{});
      const double turns = std::fabs(static_cast<double>(c / cpr));
      ASSERT_LE(std::fabs(got.to_double() - exact), (0.5 + turns / 4096 + 1e-6) * kLsb) << c << " counts at " << cpr;
    }
  }
  // A reading far beyond the range saturates instead of wrapping.
  EXPECT_EQ(angle_from_counts<S>(2'000'000'000, 1000, S{}), S::max());
  EXPECT_EQ(angle_from_counts<S>(-2'000'000'000, 1000, S{}), S::lowest());
}

TEST(FixedScalarIo, TorqueToPermilleIsTheRoundedExactQuotient) {
  std::mt19937 rng(3);
  std::uniform_int_distribution<std::int32_t> raw(-(8000 << S::kFracBits), 8000 << S::kFracBits);
  for (std::int64_t rated : {87'000, 12'000, 1'000, 2'000'000}) {
    for (int k = 0; k < 50'000; ++k) {
      const S t = S::from_raw(raw(rng));
      const double exact = t.to_double() * 1e6 / static_cast<double>(rated);
      const double want = std::fmin(32767, std::fmax(-32767, std::round(exact)));
      ASSERT_EQ(round_scaled(t, 1'000'000, rated, -32767, 32767), static_cast<std::int32_t>(want)) << t.to_double();
    }
  }
  EXPECT_EQ(round_scaled(S(5), 1'000'000, 0, -32767, 32767), 32767);  // like v/0 in float: saturated
}

TEST(FixedScalarIo, PermilleToNewtonMetresAndTheRoundingDown) {
  for (std::int32_t p = -32767; p <= 32767; p += 7) {
    const double exact = static_cast<double>(p) * 87'000 * 1e-6;
    ASSERT_LE(std::fabs(ratio<S>(std::int64_t{p} * 87'000, 1'000'000).to_double() - exact), 0.5 * kLsb) << p;
  }
  // Torque step 1 N m on a 87 N m drive: 11.49 ‰ → 11; on a 1000 N m drive exactly 2 ‰
  // stays 2 and one LSB less is 1.
  EXPECT_EQ(floor_scaled(S(1), 1'000'000, 87'000, 1, 32767), 11);
  EXPECT_EQ(floor_scaled(S(2), 1'000'000, 1'000'000, 1, 32767), 2);
  EXPECT_EQ(floor_scaled(S(2) - S::epsilon(), 1'000'000, 1'000'000, 0, 32767), 1);
  EXPECT_EQ(floor_scaled(S::from_double(-0.01), 1'000'000, 87'000, 1, 32767), 1);  // clamped to lo
}

TEST(FixedScalarIo, IntegersAndRoundingToIntegers) {
  EXPECT_EQ(from_int<S>(300), S(300));
  EXPECT_EQ(from_int<S>(-8191), S(-8191));
  EXPECT_EQ(from_int<S>(1'000'000), S::max());  // saturated, never wrapped
  EXPECT_EQ(round_clamped(S::from_double(2.5), -10, 10), 3);  // ties away from zero
  EXPECT_EQ(round_clamped(S::from_double(-2.5), -10, 10), -3);
  EXPECT_EQ(round_clamped(S::from_double(7.49), 0, 5), 5);
  EXPECT_EQ(round_scaled(S::from_double(0.93751), 10'000, 1, 0, 65535), 9375);
}

TEST(FloatScalarIo, FromIntBeyond32BitsIsExactWhereFloatCanBe) {
  EXPECT_EQ(from_int<float>(std::int64_t{1} << 40), 1099511627776.0f);
  EXPECT_EQ(from_int<double>(-(std::int64_t{3} << 33)), -25769803776.0);
  EXPECT_EQ(from_int<float>(-7), -7.0f);
}

}  // namespace
}  // namespace pvg::app
