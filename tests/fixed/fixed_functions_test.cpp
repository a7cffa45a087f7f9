// Error bounds of the fixed-point elementary functions (pvg/math/fixed_functions.hpp and
// Math<Fixed<F>>), measured against long-double <cmath> over dense grids and random
// arguments, and their documented behaviour at the edges of their domains.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "pvg/math/fixed_math.hpp"

namespace pvg {
namespace {

using ld = long double;
constexpr ld kTwo30 = 1073741824.0L;
constexpr ld kTwo32 = 4294967296.0L;
constexpr ld kPi = 3.141592653589793238462643383279502884L;

TEST(FixedFunctions, ExpIsWithinTwoLsbOfQ30ForNonPositiveArguments) {
  ld worst = 0;
  std::mt19937_64 rng(1);
  for (int t = 0; t < 1000000; ++t) {
    // x ∈ [−23, 0] in Q.32, dense near 0 and across every table step.
    const std::int64_t x = -static_cast<std::int64_t>(rng() % (std::uint64_t{23} << 32)) >> (t % 3 == 0 ? 8 : 0);
    const ld ref = std::exp(static_cast<ld>(x) / kTwo32) * kTwo30;
    worst = std::max(worst, std::fabs(fixed_fn::exp_q30(x) - ref));
  }
  std::printf("exp_q30 max error %.3Lf LSB of Q.30\n", worst);
  EXPECT_LE(worst, 2.0L);
  EXPECT_EQ(fixed_fn::exp_q30(0), 1 << 30);
  EXPECT_EQ(fixed_fn::exp_q30(std::int64_t{5} << 32), 1 << 30);  // outside the domain: exp(0)
  EXPECT_EQ(fixed_fn::exp_q30(-(std::int64_t{22} << 32)), 0);
  EXPECT_EQ(fixed_fn::exp_q30(std::numeric_limits<std::int64_t>::min() + 1), 0);
}

TEST(FixedFunctions, LogIsWithinFourLsbOfQ32) {
  ld worst = 0;
  std::mt19937_64 rng(2);
  for (int frac : {0, 16, 18, 26, 30}) {
    for (int t = 0; t < 300000; ++t) {
      const auto x = static_cast<std::uint32_t>(rng() >> (32 + t % 32));
      if (x == 0) continue;
      const ld ref = std::log(std::ldexp(static_cast<ld>(x), -frac)) * kTwo32;
      worst = std::max(worst, std::fabs(static_cast<ld>(fixed_fn::log_q32(x, frac)) - ref));
    }
  }
  std::printf("log_q32 max error %.3Lf LSB of Q.32\n", worst);
  EXPECT_LE(worst, 4.0L);
}

TEST(FixedFunctions, SqrtIsCorrectlyRounded) {
  std::mt19937_64 rng(3);
  for (int t = 0; t < 1000000; ++t) {
    const std::uint64_t n = (rng() >> 2) >> (t % 62);
    const std::uint64_t r = fixed_fn::isqrt(n);
    // round(√n) = r ⇔ (r − ½)² ≤ n < (r + ½)², i.e. r² − r < n ≤ r² + r for r ≥ 1.
    if (r == 0) {
      ASSERT_EQ(n, 0u);
    } else {
      ASSERT_GT(n, r * r - r) << n;
      ASSERT_LE(n, r * r + r) << n;
    }
  }
  EXPECT_EQ(fixed_fn::isqrt((std::uint64_t{1} << 62) - 1), 1u << 31);
}

TEST(FixedFunctions, ReciprocalIsCorrectlyRoundedAndSaturates) {
  std::mt19937_64 rng(4);
  for (int frac : {1, 16, 18, 20, 26, 30}) {
    for (int t = 0; t < 200000; ++t) {
      const auto x = static_cast<std::int32_t>(static_cast<std::uint32_t>(rng())) >> (t % 31);
      if (x == 0) continue;
      const std::int64_t exact = fixed_detail::round_div(std::int64_t{1} << (2 * frac), x);
      ASSERT_EQ(fixed_fn::reciprocal_raw(x, frac), fixed_detail::saturate(exact)) << x << " F=" << frac;
    }
  }
  EXPECT_EQ(fixed_fn::reciprocal_raw(0, 18), 2147483647);
  EXPECT_EQ(fixed_fn::reciprocal_raw(1, 18), 2147483647);   // 2^18 is beyond Q13.18
  EXPECT_EQ(fixed_fn::reciprocal_raw(-1, 18), -2147483647 - 1);
}

TEST(FixedFunctions, NormalisedDivisionHasRelativeErrorBelow2PowMinus27) {
  std::mt19937_64 rng(5);
  ld worst = 0;
  for (int t = 0; t < 300000; ++t) {
    const auto d = (rng() >> 1) >> (t % 62) | 1;
    const auto n = (static_cast<std::int64_t>(rng() >> 2) >> (t % 60)) * (t % 2 ? 1 : -1);
    if (n == 0) continue;
    const fixed_fn::Reciprocal inv = fixed_fn::reciprocal_u64(d);
    const std::int64_t q = fixed_fn::divide_by(n, 20, inv, 10, 30);
    const ld exact = static_cast<ld>(n) / static_cast<ld>(d) * std::ldexp(1.0L, 30 - 20 + 10);
    if (std::fabs(exact) > std::ldexp(1.0L, 61)) continue;  // saturated: FixedSaturation tests it
    // Relative error before the final rounding, which adds at most ½ of the output's LSB.
    const ld err = std::fabs(static_cast<ld>(q) - exact);
    ASSERT_LE(err, std::ldexp(1.0L, -27) * std::fabs(exact) + 0.5L) << n << " / " << d;
    if (std::fabs(exact) > 1e12L) worst = std::max(worst, err / std::fabs(exact));
  }
  std::printf("divide_by max relative error %.3Lg (2^-27 = %.3Lg)\n", worst, std::ldexp(1.0L, -27));
  EXPECT_LT(worst, std::ldexp(1.0L, -27));
}

TEST(FixedFunctions, SinCosAreWithinTwoLsbOfQ30) {
  std::mt19937_64 rng(6);
  ld worst = 0;
  for (int t = 0; t < 1000000; ++t) {
    const std::uint64_t turn = rng();
    const ld a = static_cast<ld>(turn) / 18446744073709551616.0L * 2 * kPi;
    const auto sc = fixed_fn::sincos_q30(turn);
    worst = std::max(worst, std::fabs(sc.sin_q30 - std::sin(a) * kTwo30));
    worst = std::max(worst, std::fabs(sc.cos_q30 - std::cos(a) * kTwo30));
  }
  std::printf("sincos_q30 max error %.3Lf LSB of Q.30\n", worst);
  EXPECT_LE(worst, 2.0L);
}

// Math<Fixed<F>>: the core's bound plus the final rounding (½ LSB of Q.F), F = 18 and 26.
template <int F>
void check_math() {
  using S = Fixed<F>;
  using M = math::Math<S>;
  const ld lsb = std::ldexp(1.0L, -F);
  std::mt19937_64 rng(F);
  ld e_exp = 0, e_log = 0, e_sqrt = 0, e_rec = 0, e_sin = 0;
  for (int t = 0; t < 200000; ++t) {
    const auto raw = static_cast<std::int32_t>(static_cast<std::uint32_t>(rng())) >> (t % 31);
    const S x = S::from_raw(raw);
    const ld v = static_cast<ld>(raw) * lsb;
    if (raw <= 0) e_exp = std::max(e_exp, std::fabs(M::exp(x).to_double() - std::exp(v)) / lsb);
    if (raw > 0) {
      e_log = std::max(e_log, std::fabs(M::log(x).to_double() - std::log(v)) / lsb);
      e_sqrt = std::max(e_sqrt, std::fabs(M::sqrt(x).to_double() - std::sqrt(v)) / lsb);
      const ld r = 1 / v;
      if (r < S::max().to_double()) e_rec = std::max(e_rec, std::fabs(M::reciprocal(x).to_double() - r) / lsb);
    }
    e_sin = std::max(e_sin, std::fabs(M::sin(x).to_double() - std::sin(v)) / lsb);
    e_sin = std::max(e_sin, std::fabs(M::cos(x).to_double() - std::cos(v)) / lsb);
  }
  std::printf("Math<Fixed<%d>> max error [LSB]: exp %.3Lf log %.3Lf sqrt %.3Lf reciprocal %.3Lf sin/cos %.3Lf\n", F,
              e_exp, e_log, e_sqrt, e_rec, e_sin);
  EXPECT_LE(e_exp, 0.5L + 2 * std::ldexp(1.0L, F - 30));
  EXPECT_LE(e_log, 0.5L + 4 * std::ldexp(1.0L, F - 32));
  EXPECT_LE(e_sqrt, 0.5L);
  EXPECT_LE(e_rec, 0.5L);
  EXPECT_LE(e_sin, 0.5L + 2 * std::ldexp(1.0L, F - 30) + 0.01L);  // + the angle-to-turn constant
  // Domain edges, as documented in fixed_math.hpp.
  EXPECT_EQ(M::exp(S(3)), S(1));
  EXPECT_EQ(M::exp(S::lowest()), S(0));
  EXPECT_EQ(M::log(S(0)), S::lowest());
  EXPECT_EQ(M::log(S(-1)), S::lowest());
  EXPECT_EQ(M::sqrt(S(-4)), S(0));
  EXPECT_EQ(M::reciprocal(S(0)), S::max());
  EXPECT_TRUE(M::is_finite(S::max()));
}

TEST(FixedFunctions, MathWrappersAddAtMostHalfAnLsb) {
  check_math<18>();
  check_math<26>();
}

}  // namespace
}  // namespace pvg
