// The Q-format scalar's rules (pvg/math/fixed.hpp): rounding to nearest with ties away
// from zero, saturation instead of wrap-around, and Eigen fixed-size matrices of it.
// References are exact 128-bit integer computations.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <limits>
#include <random>

#include "pvg/math/fixed_eigen.hpp"
#include "pvg/math/linalg.hpp"

namespace pvg {
namespace {

using i128 = __int128;
constexpr i128 kMax = 2147483647;
constexpr i128 kMin = -2147483648LL;

std::int32_t sat(i128 v) { return static_cast<std::int32_t>(v > kMax ? kMax : (v < kMin ? kMin : v)); }

// n / 2^s rounded to nearest, ties away from zero, exactly.
i128 round_exact(i128 n, int s) {
  if (s <= 0) return n * (i128{1} << -s);
  const i128 d = i128{1} << s;
  const i128 mag = n < 0 ? -n : n;
  const i128 q = (mag + d / 2) / d;
  return n < 0 ? -q : q;
}
i128 div_exact(i128 n, i128 d) {
  const bool neg = (n < 0) != (d < 0);
  const i128 un = n < 0 ? -n : n, ud = d < 0 ? -d : d;
  const i128 q = (2 * un + ud) / (2 * ud);
  return neg ? -q : q;
}

std::int32_t random_raw(std::mt19937_64& rng) {
  // Mix of full-range, small and extreme values.
  switch (rng() % 4) {
    case 0: return static_cast<std::int32_t>(static_cast<std::uint32_t>(rng()));
    case 1: return static_cast<std::int32_t>(static_cast<std::uint32_t>(rng())) >> (rng() % 31);
    case 2: return static_cast<std::int32_t>(rng() % 2 ? kMax - static_cast<i128>(rng() % 3) : kMin + static_cast<i128>(rng() % 3));
    default: return static_cast<std::int32_t>(static_cast<int>(rng() % 9) - 4);
  }
}

template <int F>
void check_arithmetic_against_exact(std::uint64_t seed) {
  using S = Fixed<F>;
  std::mt19937_64 rng(seed);
  for (int t = 0; t < 200000; ++t) {
    const std::int32_t a = random_raw(rng), b = random_raw(rng);
    const S x = S::from_raw(a), y = S::from_raw(b);
    ASSERT_EQ((x + y).raw(), sat(i128{a} + b)) << a << " + " << b;
    ASSERT_EQ((x - y).raw(), sat(i128{a} - b)) << a << " - " << b;
    ASSERT_EQ((x * y).raw(), sat(round_exact(i128{a} * b, F))) << a << " * " << b;
    ASSERT_EQ((-x).raw(), sat(-i128{a}));
    if (b != 0) {
      ASSERT_EQ((x / y).raw(), sat(div_exact(i128{a} << F, b))) << a << " / " << b;
    }
    // Symmetric rounding: negating an operand negates the product exactly (while the
    // product is in range; the range itself is one LSB asymmetric).
    const std::int32_t p = (x * y).raw();
    if (a != static_cast<std::int32_t>(kMin) && p != static_cast<std::int32_t>(kMax) && p != static_cast<std::int32_t>(kMin)) {
      ASSERT_EQ(((-x) * y).raw(), -p);
    }
  }
}

TEST(FixedScalar, ArithmeticIsTheExactResultRoundedThenSaturated) {
  check_arithmetic_against_exact<18>(1);
  check_arithmetic_against_exact<26>(2);
  check_arithmetic_against_exact<30>(3);
  check_arithmetic_against_exact<4>(4);
}

TEST(FixedScalar, RoundsToNearestWithTiesAwayFromZero) {
  using S = Fixed<4>;  // LSB 1/16
  const S half = S::from_raw(8);  // 0.5
  EXPECT_EQ((S::from_raw(1) * half).raw(), 1);    // 0.5 LSB → 1
  EXPECT_EQ((S::from_raw(-1) * half).raw(), -1);  // −0.5 LSB → −1
  EXPECT_EQ((S::from_raw(3) * half).raw(), 2);    // 1.5 LSB → 2
  EXPECT_EQ((S::from_raw(-3) * half).raw(), -2);
  EXPECT_EQ((S::from_raw(1) * S::from_raw(7)).raw(), 0);   // 7/16 LSB → 0
  EXPECT_EQ((S::from_raw(1) * S::from_raw(9)).raw(), 1);   // 9/16 LSB → 1
  EXPECT_EQ((S::from_raw(1) / S::from_raw(32)).raw(), 1);  // (1/16)/2 = ½ LSB → 1
  EXPECT_EQ((S::from_raw(-1) / S::from_raw(32)).raw(), -1);
  EXPECT_EQ(S::from_double(1.5 / 16).raw(), 2);
  EXPECT_EQ(S::from_double(-1.5 / 16).raw(), -2);
  EXPECT_EQ(S::from_double(1.49 / 16).raw(), 1);
  EXPECT_EQ(fixed_cast<3>(S::from_raw(3)).raw(), 2);   // 1.5 → 2
  EXPECT_EQ(fixed_cast<3>(S::from_raw(-3)).raw(), -2);
  EXPECT_EQ(fixed_cast<3>(S::from_raw(5)).raw(), 3);   // 2.5 → 3
}

TEST(FixedScalar, SaturatesInsteadOfWrapping) {
  using S = Fixed<18>;
  const S big = S::max(), small = S::lowest(), lsb = S::epsilon();
  EXPECT_EQ(big + lsb, big);
  EXPECT_EQ(small - lsb, small);
  EXPECT_EQ(big * S(2), big);
  EXPECT_EQ(big * S(-2), small);
  EXPECT_EQ(small * S(2), small);
  EXPECT_EQ(small * small, big);
  EXPECT_EQ(-small, big);
  EXPECT_EQ(abs(small), big);
  EXPECT_EQ(big / lsb, big);
  EXPECT_EQ(small / lsb, small);
  EXPECT_EQ(S(1) / S(0), big);
  EXPECT_EQ(S(-1) / S(0), small);
  EXPECT_EQ(S(0) / S(0), S(0));
  EXPECT_EQ(S(100000), big);   // beyond ±8192
  EXPECT_EQ(S(-100000), small);
  EXPECT_EQ(S::from_double(1e30), big);
  EXPECT_EQ(S::from_double(-1e30), small);
  EXPECT_EQ(S::from_double(std::numeric_limits<double>::infinity()), big);
  EXPECT_EQ(S::from_double(std::numeric_limits<double>::quiet_NaN()), S(0));
  EXPECT_EQ(fixed_cast<26>(S(100)), Fixed<26>::max());  // Q13.18 → Q5.26 beyond ±32
  EXPECT_EQ(fixed_cast<26>(S(-100)), Fixed<26>::lowest());
  EXPECT_EQ((fixed_mul<26>(S(50), S(50))), Fixed<26>::max());
  EXPECT_EQ((fixed_mul<26>(S(-50), S(50))), Fixed<26>::lowest());
  S acc = S(8000);
  acc += S(8000);
  EXPECT_EQ(acc, big);
}

TEST(FixedScalar, ConvertsToAndFromDoubleWithinHalfAnLsb) {
  using S = Fixed<18>;
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> d(-8000, 8000);
  for (int t = 0; t < 100000; ++t) {
    const double v = d(rng);
    EXPECT_LE(std::fabs(S::from_double(v).to_double() - v), std::ldexp(0.5, -18));
  }
  EXPECT_EQ(S(3).to_double(), 3.0);
  EXPECT_EQ(S(-7).raw(), -7 << 18);
  constexpr S kHalf = S::from_double(0.5);  // usable at compile time
  static_assert(kHalf.raw() == 1 << 17);
}

// from_float (integer arithmetic, for boards without double) is from_double(double(v)) to
// the bit: every exponent, the rounding ties, saturation, subnormals, ±0, ±inf and NaN.
template <int F>
void expect_float_conversion_is_the_double_one() {
  std::mt19937 rng(11);
  std::uniform_int_distribution<std::uint32_t> any;
  const auto expect = [](float v) {
    ASSERT_EQ(Fixed<F>::from_float(v).raw(), Fixed<F>::from_double(static_cast<double>(v)).raw())
        << "F = " << F << ", v = " << v;
  };
  for (int k = 0; k < 200000; ++k) expect(std::bit_cast<float>(any(rng)));
  for (int e = -160; e <= 40; ++e) {
    const float p = std::ldexp(1.0f, e);
    for (const float v : {p, -p, 1.5f * p, -1.5f * p, std::nextafter(p, 0.0f), std::nextafter(1.5f * p, 0.0f),
                          2.5f * p, -2.5f * p, 0.5f * p * 3.0f}) {
      expect(v);
    }
  }
  for (const float v : {0.0f, -0.0f, std::numeric_limits<float>::infinity(), -std::numeric_limits<float>::infinity(),
                        std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::denorm_min(),
                        std::numeric_limits<float>::max(), -std::numeric_limits<float>::max(),
                        std::ldexp(2147483647.0f, -F), std::ldexp(-2147483648.0f, -F), std::ldexp(2147483520.0f, -F)}) {
    expect(v);
  }
}

TEST(FixedScalar, ConvertsFromFloatAsFromItsDoubleWithoutDouble) {
  expect_float_conversion_is_the_double_one<18>();
  expect_float_conversion_is_the_double_one<26>();
  expect_float_conversion_is_the_double_one<30>();
}

TEST(FixedScalar, WorksInEigenFixedSizeMatrices) {
  using S = Fixed<20>;
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> d(-3, 3);
  Mat3<double> a, b;
  Mat3<S> fa, fb;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) {
      fa(r, c) = S::from_double(d(rng));
      fb(r, c) = S::from_double(d(rng));
      a(r, c) = fa(r, c).to_double();
      b(r, c) = fb(r, c).to_double();
    }
  }
  const Mat3<S> p = fa * fb;
  const Mat3<double> pd = a * b;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(p(r, c).to_double(), pd(r, c), 3 * std::ldexp(1.0, -20));
  }
  const Vec3<S> v(S(1), S(2), S(-2));
  EXPECT_EQ(v.squaredNorm(), S(9));
  EXPECT_EQ(v.dot(v), S(9));
  EXPECT_EQ((Mat3<S>::Identity() * v), v);
  EXPECT_EQ(Vec3<S>::Zero().sum(), S(0));
  EXPECT_EQ(cross(Vec3<S>(S(1), S(0), S(0)), Vec3<S>(S(0), S(1), S(0))), Vec3<S>(S(0), S(0), S(1)));
  EXPECT_EQ((S(2) * v)(2), S(-4));
  EXPECT_EQ(v.cwiseAbs().maxCoeff(), S(2));
}

}  // namespace
}  // namespace pvg
