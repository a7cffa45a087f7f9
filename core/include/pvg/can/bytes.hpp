// Little-endian field access in a frame's payload (CANopen and pvg frames are LE).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

namespace pvg::can {

template <std::size_t N>
constexpr void put_u16(std::array<std::uint8_t, N>& b, std::size_t at, std::uint16_t v) noexcept {
  b[at] = static_cast<std::uint8_t>(v & 0xFFu);
  b[at + 1] = static_cast<std::uint8_t>(v >> 8);
}
template <std::size_t N>
constexpr void put_u32(std::array<std::uint8_t, N>& b, std::size_t at, std::uint32_t v) noexcept {
  for (std::size_t i = 0; i < 4; ++i) b[at + i] = static_cast<std::uint8_t>((v >> (8 * i)) & 0xFFu);
}
template <std::size_t N>
constexpr void put_i16(std::array<std::uint8_t, N>& b, std::size_t at, std::int16_t v) noexcept {
  put_u16(b, at, static_cast<std::uint16_t>(v));
}
template <std::size_t N>
constexpr void put_i32(std::array<std::uint8_t, N>& b, std::size_t at, std::int32_t v) noexcept {
  put_u32(b, at, static_cast<std::uint32_t>(v));
}
template <std::size_t N>
constexpr std::uint16_t get_u16(const std::array<std::uint8_t, N>& b, std::size_t at) noexcept {
  return static_cast<std::uint16_t>(b[at] | (b[at + 1] << 8));
}
template <std::size_t N>
constexpr std::uint32_t get_u32(const std::array<std::uint8_t, N>& b, std::size_t at) noexcept {
  std::uint32_t v = 0;
  for (std::size_t i = 0; i < 4; ++i) v |= static_cast<std::uint32_t>(b[at + i]) << (8 * i);
  return v;
}
template <std::size_t N>
constexpr std::int16_t get_i16(const std::array<std::uint8_t, N>& b, std::size_t at) noexcept {
  return static_cast<std::int16_t>(get_u16(b, at));
}
template <std::size_t N>
constexpr std::int32_t get_i32(const std::array<std::uint8_t, N>& b, std::size_t at) noexcept {
  return static_cast<std::int32_t>(get_u32(b, at));
}

}  // namespace pvg::can
