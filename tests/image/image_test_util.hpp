// Small helpers shared by the image tests.
#pragma once

#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <span>
#include <string>
#include <vector>

#include "pvg/guide/engine.hpp"
#include "pvg/image/encode.hpp"
#include "pvg/image/reason.hpp"
#include "pvg/image/validate.hpp"

namespace pvg::test {

inline std::string describe(const image::ImageError& e) {
  return std::string(image::name(e.reason)) + " at byte " + std::to_string(e.offset) + " (guide " +
         std::to_string(e.guide) + ", item " + std::to_string(e.item) + ")";
}

inline image::Reason reason_of(std::span<const std::uint8_t> bytes,
                               image::LengthRule rule = image::LengthRule::exact) {
  return image::check_image<DefaultLimits>(bytes, rule).error.reason;
}

template <typename T>
void put_le(std::vector<std::uint8_t>& bytes, std::size_t at, T value) {
  for (std::size_t i = 0; i < sizeof(T); ++i) bytes.at(at + i) = static_cast<std::uint8_t>(value >> (8 * i));
}

template <typename T>
T get_le(std::span<const std::uint8_t> bytes, std::size_t at) {
  T v = 0;
  for (std::size_t i = 0; i < sizeof(T); ++i) v = static_cast<T>(v | (static_cast<T>(bytes[at + i]) << (8 * i)));
  return v;
}

inline void reseal_bytes(std::vector<std::uint8_t>& bytes) { image::seal_image(bytes); }

// Two engines tick alike: 50 ticks at one arm state, the torques compared bit for bit.
template <typename S, typename L>
void expect_same_ticks(GuideEngine<S, L>& a, GuideEngine<S, L>& b) {
  typename GuideEngine<S, L>::JointVector q, qd;
  const double q0[7] = {0.1, -0.4, 0.05, -2.2, 0.0, 1.9, 0.8};
  const double qd0[7] = {0.2, 0.1, -0.1, 0.3, 0.0, -0.2, 0.1};
  for (int i = 0; i < 7; ++i) {
    q(i) = math::cst<S>(q0[i]);
    qd(i) = math::cst<S>(qd0[i]);
  }
  for (int k = 0; k < 50; ++k) {
    const auto ta = a.tick(q, qd).torque_nm;
    const auto tb = b.tick(q, qd).torque_nm;
    ASSERT_EQ(std::memcmp(&ta, &tb, sizeof(ta)), 0) << "tick " << k;
  }
}

inline std::uint32_t float_bits(float f) {
  std::uint32_t u;
  std::memcpy(&u, &f, 4);
  return u;
}

}  // namespace pvg::test
