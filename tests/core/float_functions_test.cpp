// exp_f32 and log_f32 (core, math/float_functions.hpp) against the double <cmath>
// functions rounded to float (exp_nonpositive_f32, the tick's, against exp_f32 bit for
// bit; sincos_f32 over the angles the chain passes), in units in the last place: every float of the domain
// with a stride (PVG_ULPS_STRIDE, default 61), plus every float near the bounds and
// around 1, and the special values. `PVG_ULPS_STRIDE=1` sweeps all 2·10⁹ floats of
// each domain (about two minutes in the release build): the figures in docs/timing.md.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <limits>

#include "pvg/math/float_functions.hpp"
#include "pvg/math/scalar.hpp"

namespace pvg::math {
namespace {

std::uint32_t stride() {
  const char* s = std::getenv("PVG_ULPS_STRIDE");
  const long v = s != nullptr ? std::strtol(s, nullptr, 10) : 61;
  return v >= 1 ? static_cast<std::uint32_t>(v) : 61u;
}

// Distance in floats between two non-negative finite floats (or +inf).
std::uint32_t ulps_apart(float a, float b) {
  const auto ia = std::bit_cast<std::uint32_t>(a);
  const auto ib = std::bit_cast<std::uint32_t>(b);
  return ia > ib ? ia - ib : ib - ia;
}

struct Worst {
  std::uint32_t ulps = 0;
  float at = 0.0f;
  std::uint64_t count = 0;
  std::uint64_t off = 0;  // results not equal to the rounded reference
  void see(float x, float got, float want) {
    ++count;
    const std::uint32_t u = ulps_apart(got, want);
    if (u != 0) ++off;
    if (u > ulps) {
      ulps = u;
      at = x;
    }
  }
  void print(const char* function) const {
    std::printf("%s: %llu arguments, %llu not the rounded result, worst %u ulp at %.9g\n", function,
                static_cast<unsigned long long>(count), static_cast<unsigned long long>(off), ulps,
                static_cast<double>(at));
  }
};

float exp_reference(float x) { return static_cast<float>(std::exp(static_cast<double>(x))); }
float log_reference(float x) { return static_cast<float>(std::log(static_cast<double>(x))); }

// Every float with bit patterns in [from, to] (one sign), with the given stride.
template <typename F>
void sweep(std::uint32_t from, std::uint32_t to, std::uint32_t step, F&& f) {
  for (std::uint64_t b = from; b <= to; b += step) f(std::bit_cast<float>(static_cast<std::uint32_t>(b)));
}

constexpr std::uint32_t kSign = 0x80000000u;
constexpr std::uint32_t kMaxArgBits = 0x42b17218u;     // 88.72284: the first float whose exp overflows
constexpr std::uint32_t kMinArgBits = 0x42cff1b5u;     // |−103.97208|: below, exp rounds to 0
constexpr std::uint32_t kInfBits = 0x7f800000u;

TEST(FloatFunctions, ExpIsWithinOneUlpOverItsWholeDomain) {
  Worst w;
  const auto check = [&](float x) { w.see(x, exp_f32(x), exp_reference(x)); };
  const std::uint32_t step = stride();
  sweep(0, kMaxArgBits + 64, step, check);                  // [0, 88.72] and a little past
  sweep(kSign, kSign | (kMinArgBits + 64), step, check);    // [−103.98, −0]
  // Every float next to the bounds, where the result overflows, turns subnormal or rounds to 0.
  sweep(kMaxArgBits - 4096, kMaxArgBits + 4096, 1, check);
  sweep(kSign | (kMinArgBits - 65536), kSign | (kMinArgBits + 4096), 1, check);
  sweep(kSign | 0x42aeac50u, kSign | (0x42aeac50u + 65536), 1, check);  // around −87.34: the last normal result
  w.print("exp_f32");
  EXPECT_LE(w.ulps, 1u) << "at " << w.at;
}

TEST(FloatFunctions, ExpSpecialValues) {
  constexpr float inf = std::numeric_limits<float>::infinity();
  EXPECT_EQ(exp_f32(0.0f), 1.0f);
  EXPECT_EQ(exp_f32(-0.0f), 1.0f);
  EXPECT_EQ(exp_f32(std::numeric_limits<float>::denorm_min()), 1.0f);
  EXPECT_EQ(exp_f32(inf), inf);
  EXPECT_EQ(exp_f32(-inf), 0.0f);
  EXPECT_EQ(exp_f32(1000.0f), inf);
  EXPECT_EQ(exp_f32(-1000.0f), 0.0f);
  EXPECT_TRUE(std::isnan(exp_f32(std::numeric_limits<float>::quiet_NaN())));
  EXPECT_EQ(exp_f32(1.0f), exp_reference(1.0f));
  // The core's own calls: the softmax maximum exp(0), a responsibility, a soft factor's
  // subnormal exp(−½d²) as the worst case has them.
  for (const float x : {-0.4f, -5.0f, -78.0f, -90.0f, -100.5f}) EXPECT_LE(ulps_apart(exp_f32(x), exp_reference(x)), 1u) << x;
  EXPECT_GT(exp_f32(-100.5f), 0.0f);
  EXPECT_LT(exp_f32(-100.5f), std::numeric_limits<float>::min());
}

// The tick's exp (arguments ≤ 0) must be exp_f32 to the bit, or the float outputs move.
TEST(FloatFunctions, ExpNonpositiveIsExpF32BitForBit) {
  std::uint64_t count = 0, differ = 0;
  float first_differing = 0.0f;
  const auto check = [&](float x) {
    ++count;
    if (std::bit_cast<std::uint32_t>(exp_nonpositive_f32(x)) != std::bit_cast<std::uint32_t>(exp_f32(x))) {
      if (differ++ == 0) first_differing = x;
    }
  };
  const std::uint32_t step = stride() > 13 ? 13 : stride();  // every 13th negative float at least
  sweep(kSign, kSign | (kMinArgBits + 65536), step, check);                      // [−103.98, −0]
  sweep(kSign | (kMinArgBits - 65536), kSign | (kMinArgBits + 4096), 1, check);  // the bound
  sweep(kSign | 0x42aeac50u, kSign | (0x42aeac50u + 65536), 1, check);           // the last normal results
  sweep(kSign, kSign | 65536, 1, check);                                         // −0 and the tiniest
  for (const float x : {-std::numeric_limits<float>::infinity(), -std::numeric_limits<float>::max(), -1000.0f,
                        -std::numeric_limits<float>::denorm_min()}) {
    check(x);
  }
  std::printf("exp_nonpositive_f32: %llu arguments, %llu differ from exp_f32\n", static_cast<unsigned long long>(count),
              static_cast<unsigned long long>(differ));
  EXPECT_EQ(differ, 0u) << "first at " << first_differing;
  EXPECT_TRUE(std::isnan(exp_nonpositive_f32(std::numeric_limits<float>::quiet_NaN())));
  EXPECT_EQ(exp_nonpositive_f32(-0.0f), 1.0f);
}

// The paired form gives each argument the value it has alone, whichever of the two is
// out of range.
TEST(FloatFunctions, ExpNonpositivePairIsTwoSingles) {
  std::uint32_t state = 12345u;
  const auto next = [&] {
    state = state * 1664525u + 1013904223u;
    return state;
  };
  const auto same = [](float a, float b) { return std::bit_cast<std::uint32_t>(a) == std::bit_cast<std::uint32_t>(b); };
  constexpr float kNan = std::numeric_limits<float>::quiet_NaN();
  const float edges[] = {-0.0f, -1e-30f, -0.4f, -87.33f, -103.9f, -103.98f, -200.0f,
                         -std::numeric_limits<float>::infinity(), kNan};
  int checked = 0;
  for (int i = 0; i < 200000; ++i) {
    const float x0 = -std::bit_cast<float>((next() >> 1) % (kMinArgBits + 4096));  // any float in [−104, −0]
    const float x1 = i % 50 == 0 ? edges[(i / 50) % 9] : -std::bit_cast<float>((next() >> 1) % (kMinArgBits + 4096));
    float y0 = 0.0f, y1 = 0.0f;
    exp_nonpositive_f32x2(x0, x1, y0, y1);
    ASSERT_TRUE(same(y0, exp_nonpositive_f32(x0))) << x0;
    ASSERT_TRUE(same(y1, exp_nonpositive_f32(x1)) || (std::isnan(y1) && std::isnan(x1))) << x1;
    exp_nonpositive_f32x2(x1, x0, y1, y0);  // and the other way round
    ASSERT_TRUE(same(y0, exp_nonpositive_f32(x0))) << x0;
    ++checked;
  }
  EXPECT_EQ(checked, 200000);
}

// Ordered distance in floats between two finite floats of any sign (±0 the same).
std::uint32_t signed_ulps_apart(float a, float b) {
  const auto key = [](float v) {
    const auto i = std::bit_cast<std::uint32_t>(v);
    return (i & kSign) != 0 ? kSign - (i & ~kSign) : kSign + i;
  };
  const std::uint32_t ka = key(a), kb = key(b);
  return ka > kb ? ka - kb : kb - ka;
}

// The chain's sin and cos: every angle it passes unreduced (|x| ≤ 64, math/angle.hpp).
TEST(FloatFunctions, SinCosAreWithinTwoUlpForEveryAngleTheChainPasses) {
  std::uint32_t worst_sin = 0, worst_cos = 0;
  float worst_sin_at = 0.0f, worst_cos_at = 0.0f;
  std::uint64_t count = 0, off = 0;
  const auto check = [&](float x) {
    float s = 0.0f, c = 0.0f;
    sincos_f32(x, s, c);
    const double xd = static_cast<double>(x);
    const std::uint32_t us = signed_ulps_apart(s, static_cast<float>(std::sin(xd)));
    const std::uint32_t uc = signed_ulps_apart(c, static_cast<float>(std::cos(xd)));
    ++count;
    if (us != 0 || uc != 0) ++off;
    if (us > worst_sin) worst_sin = us, worst_sin_at = x;
    if (uc > worst_cos) worst_cos = uc, worst_cos_at = x;
  };
  constexpr std::uint32_t k64Bits = 0x42800000u;  // 64
  const std::uint32_t step = stride();
  sweep(0, k64Bits, step, check);
  sweep(kSign, kSign | k64Bits, step, check);
  sweep(0, 65536, 1, check);  // the tiniest angles
  // Every float next to the quadrant seams (odd multiples of π/4) and the multiples of
  // π/2 (where sin or cos passes through 0) up to 64.
  for (int m = 1; m <= 81; ++m) {
    const auto at = std::bit_cast<std::uint32_t>(static_cast<float>(m * 0.78539816339744831));
    sweep(at - 2048, at + 2048, 1, check);
    sweep(kSign | (at - 2048), kSign | (at + 2048), 1, check);
  }
  std::printf("sincos_f32: %llu angles, %llu with sin or cos not the rounded result, worst sin %u ulp at %.9g, "
              "worst cos %u ulp at %.9g\n",
              static_cast<unsigned long long>(count), static_cast<unsigned long long>(off), worst_sin,
              static_cast<double>(worst_sin_at), worst_cos, static_cast<double>(worst_cos_at));
  EXPECT_LE(worst_sin, 2u) << "at " << worst_sin_at;
  EXPECT_LE(worst_cos, 2u) << "at " << worst_cos_at;
}

TEST(FloatFunctions, SinCosSpecialValues) {
  constexpr float inf = std::numeric_limits<float>::infinity();
  float s = 1.0f, c = 1.0f;
  sincos_f32(0.0f, s, c);
  EXPECT_EQ(s, 0.0f);
  EXPECT_EQ(c, 1.0f);
  for (const float x : {inf, -inf, std::numeric_limits<float>::quiet_NaN()}) {
    sincos_f32(x, s, c);
    EXPECT_TRUE(std::isnan(s) && std::isnan(c)) << x;
  }
  // The quadrants' signs: sin and cos of ±π/2, π, 3π/2 land on ±1 and 0 within 2 ulp.
  sincos_f32(3.14159274f, s, c);
  EXPECT_NEAR(s, 0.0f, 1e-7f);
  EXPECT_EQ(c, -1.0f);
  sincos_f32(-1.57079637f, s, c);
  EXPECT_EQ(s, -1.0f);
  EXPECT_NEAR(c, 0.0f, 1e-7f);
  sincos_f32(4.71238899f, s, c);
  EXPECT_EQ(s, -1.0f);
  EXPECT_NEAR(c, 0.0f, 1e-7f);
}

TEST(FloatFunctions, LogIsWithinOneUlpForEveryPositiveFloat) {
  Worst w;
  const auto check = [&](float x) { w.see(x, log_f32(x), log_reference(x)); };
  sweep(1, kInfBits - 1, stride(), check);  // every positive finite float, subnormals included
  sweep(0x3f800000u - 65536, 0x3f800000u + 65536, 1, check);  // around 1, where ln x → 0
  sweep(0x3f3504f3u - 4096, 0x3f3504f3u + 4096, 1, check);    // around √½, the reduction's seam
  sweep(0x3fb504f3u - 4096, 0x3fb504f3u + 4096, 1, check);    // around √2
  sweep(1, 65536, 1, check);                                   // the smallest subnormals
  w.print("log_f32");
  EXPECT_LE(w.ulps, 1u) << "at " << w.at;
}

// The paired log gives each argument the value it has alone: normal, subnormal, 0,
// negative, ∞ and NaN on either side.
TEST(FloatFunctions, LogPairIsTwoSingles) {
  std::uint32_t state = 777u;
  const auto next = [&] {
    state = state * 1664525u + 1013904223u;
    return state;
  };
  const auto same = [](float a, float b) {
    return std::bit_cast<std::uint32_t>(a) == std::bit_cast<std::uint32_t>(b) || (std::isnan(a) && std::isnan(b));
  };
  const float edges[] = {1.0f, 2.5e-5f, std::numeric_limits<float>::min(), 1e-39f, 0.0f, -1.0f,
                         std::numeric_limits<float>::infinity(), std::numeric_limits<float>::quiet_NaN()};
  for (int i = 0; i < 200000; ++i) {
    const float x0 = std::bit_cast<float>((next() >> 1) % kInfBits);  // any positive finite float
    const float x1 = i % 50 == 0 ? edges[(i / 50) % 8] : std::bit_cast<float>((next() >> 1) % kInfBits);
    float y0 = 0.0f, y1 = 0.0f;
    log_f32x2(x0, x1, y0, y1);
    ASSERT_TRUE(same(y0, log_f32(x0))) << x0;
    ASSERT_TRUE(same(y1, log_f32(x1))) << x1;
    log_f32x2(x1, x0, y1, y0);
    ASSERT_TRUE(same(y0, log_f32(x0))) << x0;
    ASSERT_TRUE(same(y1, log_f32(x1))) << x1;
  }
}

TEST(FloatFunctions, LogSpecialValues) {
  constexpr float inf = std::numeric_limits<float>::infinity();
  EXPECT_EQ(log_f32(1.0f), 0.0f);
  EXPECT_EQ(log_f32(0.0f), -inf);
  EXPECT_EQ(log_f32(-0.0f), -inf);
  EXPECT_EQ(log_f32(inf), inf);
  EXPECT_TRUE(std::isnan(log_f32(-1.0f)));
  EXPECT_TRUE(std::isnan(log_f32(-inf)));
  EXPECT_TRUE(std::isnan(log_f32(std::numeric_limits<float>::quiet_NaN())));
  EXPECT_EQ(log_f32(2.0f), log_reference(2.0f));
}

TEST(FloatFunctions, MathFloatUsesThem) {
  // The core reaches them through Math<float>; double stays on <cmath>.
  EXPECT_EQ(math::exp(-90.0f), exp_f32(-90.0f));
  EXPECT_EQ(math::log(9.0e-3f), log_f32(9.0e-3f));
  EXPECT_EQ(math::exp(-90.0), std::exp(-90.0));
  EXPECT_EQ(math::exp_nonpositive(-90.0f), exp_f32(-90.0f));
  EXPECT_EQ(math::exp_nonpositive(-90.0), std::exp(-90.0));
  double d0 = 0.0, d1 = 0.0;
  math::exp_nonpositive_pair(-1.5, -0.25, d0, d1);
  EXPECT_EQ(d0, std::exp(-1.5));
  EXPECT_EQ(d1, std::exp(-0.25));
  float s = 0.0f, c = 0.0f, s_ref = 0.0f, c_ref = 0.0f;
  math::sincos(2.5f, s, c);
  sincos_f32(2.5f, s_ref, c_ref);
  EXPECT_EQ(s, s_ref);
  EXPECT_EQ(c, c_ref);
  math::sincos(2.5, d0, d1);  // double: <cmath>
  EXPECT_EQ(d0, std::sin(2.5));
  EXPECT_EQ(d1, std::cos(2.5));
}

}  // namespace
}  // namespace pvg::math
