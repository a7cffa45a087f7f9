// math::reduce_angle (math/angle.hpp): inside ±64 rad the angle is untouched, bit for bit;
// beyond, the reduced angle has the same sine and cosine to float precision of the turn,
// lies in about [−π, π], and absurd, infinite and NaN inputs give a defined result.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>

#include "pvg/math/angle.hpp"

namespace pvg::math {
namespace {

constexpr double kPi = 3.14159265358979323846;

template <typename S>
bool same_bits(S a, S b) {
  return std::memcmp(&a, &b, sizeof a) == 0;
}

TEST(ReduceAngle, InsideTheJointRangeTheAngleIsUntouched) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-64, 64);
  for (int i = 0; i < 100000; ++i) {
    const double d = u(rng);
    const float f = static_cast<float>(d);
    ASSERT_TRUE(same_bits(reduce_angle(d), d)) << d;
    ASSERT_TRUE(same_bits(reduce_angle(f), f)) << f;
  }
  EXPECT_TRUE(same_bits(reduce_angle(3.7525f), 3.7525f)) << "the Panda's joint 6 upper limit";
  EXPECT_TRUE(same_bits(reduce_angle(-0.0f), -0.0f));
}

// The reduced float angle's sin and cos, against the exact (double) sin and cos of the
// float input: the error is that of representing θ mod 2π, |k| · 2π · 2⁻²⁴ at most
// plus a few ulp, here checked to 1e-6 · (1 + |k|).
TEST(ReduceAngle, BeyondTheRangeSinAndCosAreKept) {
  std::mt19937 rng(5);
  for (const double span : {1e3, 2000 * kPi + 1, 1e5, 1e7}) {
    std::uniform_real_distribution<double> u(-span, span);
    for (int i = 0; i < 20000; ++i) {
      const float theta = static_cast<float>(u(rng));
      const float r = reduce_angle(theta);
      const double turns = std::fabs(static_cast<double>(theta)) / (2 * kPi);
      ASSERT_LE(std::fabs(r), 64.0f) << theta;
      if (std::fabs(theta) > 64.0f) {
        ASSERT_LE(std::fabs(r), 3.1416f + 1e-6f * static_cast<float>(turns)) << theta;
      }
      const double tol = 1e-6 * (1 + turns);
      ASSERT_NEAR(std::sin(static_cast<double>(r)), std::sin(static_cast<double>(theta)), tol) << theta;
      ASSERT_NEAR(std::cos(static_cast<double>(r)), std::cos(static_cast<double>(theta)), tol) << theta;
    }
  }
  // Double: to double precision.
  for (const double theta : {65.0, -100.0, 2000 * kPi + 0.25, -123456.789}) {
    const double r = reduce_angle(theta);
    EXPECT_LE(std::fabs(r), kPi + 1e-9);
    EXPECT_NEAR(std::sin(r), std::sin(theta), 1e-9 * (1 + std::fabs(theta)));
    EXPECT_NEAR(std::cos(r), std::cos(theta), 1e-9 * (1 + std::fabs(theta)));
  }
}

TEST(ReduceAngle, AbsurdInfiniteAndNanInputsAreDefined) {
  EXPECT_EQ(reduce_angle(1e30f), 0.0f) << "no fraction of a turn left in the float";
  EXPECT_EQ(reduce_angle(-3e8f), 0.0f);
  EXPECT_EQ(reduce_angle(std::numeric_limits<float>::infinity()), 0.0f);
  EXPECT_EQ(reduce_angle(-std::numeric_limits<double>::infinity()), 0.0);
  EXPECT_TRUE(std::isnan(reduce_angle(std::numeric_limits<float>::quiet_NaN())));
  EXPECT_LE(std::fabs(reduce_angle(2.5e7f)), 3.2f) << "just under 2^22 turns still reduces";
}

}  // namespace
}  // namespace pvg::math
