// Where the validator reads an image from: a byte span (a file read on the host,
// memory-mapped flash) or anything else with the same two calls (see slots.hpp for
// flash through the HAL). Reads are bounded by size(); a source never reads past it.
#pragma once

#include <concepts>
#include <cstdint>
#include <cstring>
#include <limits>
#include <span>

namespace pvg::image {

template <typename T>
concept ByteSource = requires(const T& s, std::uint32_t offset, std::span<std::uint8_t> out) {
  { s.size() } -> std::same_as<std::uint32_t>;         // bytes available [bytes]
  { s.read(offset, out) } -> std::same_as<bool>;       // false: out of range or I/O error
};

class SpanSource {
 public:
  explicit SpanSource(std::span<const std::uint8_t> bytes) noexcept : bytes_(bytes) {}

  std::uint32_t size() const noexcept {
    constexpr std::size_t kMax = std::numeric_limits<std::uint32_t>::max();
    return static_cast<std::uint32_t>(bytes_.size() < kMax ? bytes_.size() : kMax);
  }
  bool read(std::uint32_t offset, std::span<std::uint8_t> out) const noexcept {
    if (offset > size() || out.size() > size() - offset) return false;
    if (!out.empty()) std::memcpy(out.data(), bytes_.data() + offset, out.size());
    return true;
  }

 private:
  std::span<const std::uint8_t> bytes_;
};

static_assert(ByteSource<SpanSource>);

}  // namespace pvg::image
