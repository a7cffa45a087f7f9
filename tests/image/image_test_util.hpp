// Small helpers shared by the image tests.
#pragma once

#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <span>
#include <string>
#include <vector>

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

inline std::uint32_t float_bits(float f) {
  std::uint32_t u;
  std::memcpy(&u, &f, 4);
  return u;
}

}  // namespace pvg::test
