// SHA-256 (FIPS 180-4), incremental and allocation-free, so an image can be hashed
// straight out of flash in chunks of any size. The whole state is 108 bytes.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

namespace pvg::crypto {

inline constexpr std::size_t kSha256DigestBytes = 32;
inline constexpr std::size_t kSha256BlockBytes = 64;
using Sha256Digest = std::array<std::uint8_t, kSha256DigestBytes>;

class Sha256 {
 public:
  Sha256() noexcept { reset(); }

  void reset() noexcept;
  // Feeds bytes; may be called any number of times with any lengths (0 included).
  void update(std::span<const std::uint8_t> bytes) noexcept;
  // Pads, returns the digest and resets, so the object can hash the next message.
  Sha256Digest finish() noexcept;

 private:
  void compress(const std::uint8_t* block) noexcept;

  std::array<std::uint32_t, 8> state_{};
  std::array<std::uint8_t, kSha256BlockBytes> buffer_{};
  std::uint64_t total_bytes_ = 0;  // message length so far [bytes]
  std::size_t buffered_ = 0;       // bytes waiting in buffer_
};

// One-shot convenience.
Sha256Digest sha256(std::span<const std::uint8_t> bytes) noexcept;

}  // namespace pvg::crypto
